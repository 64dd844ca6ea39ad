# Benchmarks. The Embree peer is optional: built only when Embree 3 is installed.
find_package(embree 3 QUIET)
if(embree_FOUND)
  # The peer replays the renderer's own queries: it links the recording
  # build of the aggregate (scene/ray_log.h), whose objects come before the
  # core library on the link line and so stand in for its aggregate.
  add_executable(rtpeer peer.cpp ${PROJECT_SOURCE_DIR}/Raytracer/core/scene/aggregate.cpp)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/Raytracer/core/scene/aggregate.cpp TARGET_DIRECTORY rtpeer
                              PROPERTIES COMPILE_DEFINITIONS RT_RAY_LOG=1)
  target_link_libraries(rtpeer PRIVATE rtapp embree CLI11::CLI11)
  set_target_properties(rtpeer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  add_executable(rtmeshpeer mesh_peer.cpp)
  target_link_libraries(rtmeshpeer PRIVATE rtapp embree CLI11::CLI11)
  set_target_properties(rtmeshpeer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  # The same peers compiled into each wide copy (app/isa.h): rtpeer_avx2,
  # rtmeshpeer_avx2 and so on, for figures per instruction set. Built on
  # request (ninja -C build rtpeer_avx2), not by default: CI does not run them.
  foreach(isa IN LISTS RT_ISAS)
    add_executable(rtpeer_${isa} EXCLUDE_FROM_ALL peer.cpp ${PROJECT_SOURCE_DIR}/Raytracer/core/scene/aggregate.cpp)
    set_source_files_properties(${PROJECT_SOURCE_DIR}/Raytracer/core/scene/aggregate.cpp TARGET_DIRECTORY rtpeer_${isa}
                                PROPERTIES COMPILE_DEFINITIONS RT_RAY_LOG=1)
    add_executable(rtmeshpeer_${isa} EXCLUDE_FROM_ALL mesh_peer.cpp)
    foreach(peer rtpeer_${isa} rtmeshpeer_${isa})
      target_compile_options(${peer} PRIVATE ${rt_${isa}_flags})
      target_compile_definitions(${peer} PRIVATE rt=rt_${isa})
      target_link_libraries(${peer} PRIVATE rtapp_${isa} embree CLI11::CLI11)
      set_target_properties(${peer} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
    endforeach()
  endforeach()
  message(STATUS "raytracer: Embree ${embree_VERSION} found: building bench/rtpeer and bench/rtmeshpeer")
else()
  message(STATUS "raytracer: Embree 3 not found: bench/rtpeer and bench/rtmeshpeer (the side-by-side peers) are skipped")
endif()

# The cost of an area-light sample beside its shadow ray (issue 9's figure).
add_executable(rtlightcost light_cost.cpp)
target_link_libraries(rtlightcost PRIVATE rtapp CLI11::CLI11)
set_target_properties(rtlightcost PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Where methods fail: naive against ours (bench/stability.sh charts it).
add_executable(rtstability stability.cpp)
target_link_libraries(rtstability PRIVATE rtapp CLI11::CLI11)
set_target_properties(rtstability PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The width layer beside Google Highway on one kernel (optional: libhwy-dev).
find_package(hwy QUIET)
if(hwy_FOUND)
  add_executable(rtsimdpeer simd_peer.cpp)
  target_include_directories(rtsimdpeer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # Highway re-includes the file per target
  target_link_libraries(rtsimdpeer PRIVATE rtcore hwy::hwy)
  set_target_properties(rtsimdpeer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()
