#pragma once
// One name table per enum: the names scene files, the command line, --stats,
// the window's title and bench/rtpeer use, so that none of them can disagree.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scene/camera.h"
#include "scene/light.h"
#include "scene/material.h"
#include "scene/settings.h"

namespace rt {

template <class E>
struct NameTable;  // entries: (value, name) for every value of E, in declaration order

template <>
struct NameTable<Projection> {
    static constexpr std::array<std::pair<Projection, std::string_view>, 2> entries{
        {{Projection::Perspective, "perspective"}, {Projection::Orthographic, "orthographic"}}};
};
template <>
struct NameTable<Structure> {
    static constexpr std::array<std::pair<Structure, std::string_view>, 3> entries{
        {{Structure::None, "none"}, {Structure::Bvh, "bvh"}, {Structure::Mix, "mix"}}};
};
template <>
struct NameTable<BvhBuilder> {
    static constexpr std::array<std::pair<BvhBuilder, std::string_view>, 2> entries{
        {{BvhBuilder::Median, "median"}, {BvhBuilder::Sah, "sah"}}};
};
template <>
struct NameTable<LightStrategy> {
    static constexpr std::array<std::pair<LightStrategy, std::string_view>, 2> entries{
        {{LightStrategy::Area, "area"}, {LightStrategy::SolidAngle, "solid-angle"}}};
};
template <>
struct NameTable<IntegratorKind> {
    static constexpr std::array<std::pair<IntegratorKind, std::string_view>, 2> entries{
        {{IntegratorKind::Whitted, "whitted"}, {IntegratorKind::Path, "path"}}};
};
template <>
struct NameTable<SamplerKind> {
    static constexpr std::array<std::pair<SamplerKind, std::string_view>, 4> entries{
        {{SamplerKind::Random, "random"},
         {SamplerKind::Stratified, "stratified"},
         {SamplerKind::Cmj, "cmj"},
         {SamplerKind::Sobol, "sobol"}}};
};
template <>
struct NameTable<MaterialKind> {
    static constexpr std::array<std::pair<MaterialKind, std::string_view>, 3> entries{
        {{MaterialKind::Diffuse, "diffuse"},
         {MaterialKind::Reflective, "reflective"},
         {MaterialKind::Dielectric, "dielectric"}}};
};
template <>
struct NameTable<LightType> {
    static constexpr std::array<std::pair<LightType, std::string_view>, 3> entries{
        {{LightType::Point, "point"}, {LightType::Rect, "rect"}, {LightType::Sphere, "sphere"}}};
};

template <class E>
constexpr const char* name(E e) {
    for (const auto& [v, n] : NameTable<E>::entries)
        if (v == e) return n.data();  // the literals are NUL-terminated
    return "?";
}

template <class E>
std::optional<E> from_name(std::string_view s) {
    for (const auto& [v, n] : NameTable<E>::entries)
        if (n == s) return v;
    return std::nullopt;
}

template <class E>
std::vector<std::string> all_names() {
    std::vector<std::string> out;
    for (const auto& entry : NameTable<E>::entries) out.emplace_back(entry.second);
    return out;
}

// "none, bvh, mix", or with quote = "\"": "\"none\", \"bvh\", \"mix\"".
template <class E>
std::string name_list(std::string_view quote = "") {
    std::string out;
    for (const auto& entry : NameTable<E>::entries)
        out +=
            std::string(out.empty() ? "" : ", ") + std::string(quote) + std::string(entry.second) + std::string(quote);
    return out;
}

}  // namespace rt
