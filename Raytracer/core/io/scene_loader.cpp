#include "io/scene_loader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include <toml++/toml.h>
#include <glm/geometric.hpp>

#include "base/error.h"
#include "base/nearest.h"
#include "geometry/mesh.h"
#include "geometry/plane.h"
#include "geometry/rect.h"
#include "geometry/sphere.h"
#include "io/image_file.h"
#include "io/names.h"
#include "io/obj.h"
#include "io/setting_table.h"
#include "io/texture_file.h"
#include "io/toml_depth.h"
#include "math/unit_vector.h"
#include "render/adaptive.h"

namespace rt {

namespace {

// Reads one table of a scene file, remembering which keys were used so that a
// misspelt key is an error rather than a silently ignored default.
class Reader {
public:
    Reader(const toml::table& table, std::string context, const std::string& file)
        : table_(table), context_(std::move(context)), file_(file) {}

    FileLoc loc(const toml::node& n) const { return {file_, int(n.source().begin.line), int(n.source().begin.column)}; }
    FileLoc loc() const { return loc(table_); }
    [[noreturn]] void fail(const toml::node& n, const std::string& what) const { throw InputError(loc(n), what); }
    [[noreturn]] void fail(const std::string& what) const { throw InputError(loc(), what); }
    // At the key's value when present, else at the table.
    [[noreturn]] void fail_at(const char* key, const std::string& what) const {
        if (const toml::node* n = find(key)) fail(*n, what);
        fail(what);
    }

    // Every key of the table must be one of `allowed`.
    void check_keys(std::initializer_list<const char*> allowed) const { check_keys(std::vector<const char*>(allowed)); }
    void check_keys(const std::vector<const char*>& allowed) const {
        for (auto&& [key, node] : table_) {
            bool ok = false;
            for (const char* a : allowed) ok = ok || key.str() == a;
            if (ok) continue;
            std::string list;
            for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
            const std::string k(key.str());
            std::string near = nearest(k, std::vector<std::string>(allowed.begin(), allowed.end()));
            // Words a newcomer uses for a key of another name.
            static const std::pair<const char*, const char*> meant[] = {
                {"colour", "color"},   {"colour", "albedo"},   {"color", "albedo"},    {"diffuse", "albedo"},
                {"pos", "position"},   {"origin", "position"}, {"center", "position"}, {"eye", "position"},
                {"target", "look_at"}, {"samples", "spp"}};
            for (const auto& m : meant)
                if (near.empty() && k == m.first)
                    for (const char* a : allowed)
                        if (std::string(a) == m.second) near = m.second;
            throw InputError({file_, int(key.source().begin.line), int(key.source().begin.column)},
                             "unknown key '" + k + "' in " + context_ +
                                 (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; allowed: " + list);
        }
    }

    const toml::node* find(const char* key) const { return table_.get(key); }
    bool has(const char* key) const { return find(key) != nullptr; }

    const toml::node& require(const char* key) const {
        const toml::node* n = find(key);
        if (!n) fail(context_ + " needs the key '" + key + "'");
        return *n;
    }

    double number(const toml::node& n, const char* key) const {
        if (!n.is_number())
            fail(n, "'" + std::string(key) + "' in " + context_ + " must be a number, not " + type_name(n));
        const double v = n.is_integer() ? double(n.as_integer()->get()) : n.as_floating_point()->get();
        if (!std::isfinite(v))
            fail(n, "'" + std::string(key) + "' in " + context_ + " must be finite, not " + format(v));
        return v;
    }
    // A number as the renderer stores it, a 32-bit float: refused when it
    // overflows the float range or when a non-zero value rounds to zero
    // (rather than rendering something else than what the file says).
    float real(const toml::node& n, const char* key) const {
        const double v = number(n, key);
        if (std::abs(v) > double(std::numeric_limits<float>::max()))
            fail(n, "'" + std::string(key) + "' in " + context_ +
                        " is too large for 32-bit floats (at most 3.4e38), not " + format(v));
        const float f = float(v);
        if (v != 0.0 && f == 0.0f)
            fail(n, "'" + std::string(key) + "' in " + context_ +
                        " is too small for 32-bit floats (it rounds to 0), not " + format(v));
        return f;
    }
    float real(const char* key) const { return real(require(key), key); }
    float real(const char* key, float fallback) const { return has(key) ? real(key) : fallback; }

    // The value, required when no fallback is given, checked against 0.
    float positive(const char* key, std::optional<float> fallback = {}) const {
        const float v = fallback ? real(key, *fallback) : real(key);
        if (!(v > 0.0f)) fail_at(key, "'" + std::string(key) + "' in " + context_ + " must be > 0, not " + format(v));
        return v;
    }
    float fraction(const char* key, float fallback) const {  // in [0, 1]
        const float v = real(key, fallback);
        if (!(v >= 0.0f && v <= 1.0f))
            fail_at(key, "'" + std::string(key) + "' in " + context_ + " must be in [0, 1], not " + format(v));
        return v;
    }
    float non_negative(const char* key, float fallback) const {
        const float v = real(key, fallback);
        if (v < 0.0f) fail_at(key, "'" + std::string(key) + "' in " + context_ + " must be >= 0, not " + format(v));
        return v;
    }

    std::int64_t integer(const char* key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const {
        const toml::node* n = find(key);
        if (!n) return fallback;
        if (!n->is_integer())
            fail(*n, "'" + std::string(key) + "' in " + context_ + " must be an integer, not " + type_name(*n));
        const std::int64_t v = n->as_integer()->get();
        if (v < lo || v > hi)
            fail(*n, "'" + std::string(key) + "' in " + context_ + " must be in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], not " + std::to_string(v));
        return v;
    }

    glm::vec3 vec3(const toml::node& n, const char* key) const {
        const toml::array* a = n.as_array();
        if (!a || a->size() != 3)
            fail(n, "'" + std::string(key) + "' in " + context_ + " must be an array of 3 numbers, like [0, 1, 0]");
        glm::vec3 v;
        for (int i = 0; i < 3; ++i) v[i] = real(*a->get(std::size_t(i)), key);
        return v;
    }
    glm::vec3 vec3(const char* key) const { return vec3(require(key), key); }
    glm::vec3 vec3(const char* key, glm::vec3 fallback) const { return has(key) ? vec3(key) : fallback; }

    glm::vec3 direction(const char* key) const {
        const glm::vec3 v = vec3(key);
        if (v == glm::vec3(0.0f))
            fail_at(key, "'" + std::string(key) + "' in " + context_ + " must not be the zero vector");
        return v;
    }
    glm::vec3 color(const char* key, glm::vec3 fallback, float max) const {
        const glm::vec3 c = vec3(key, fallback);
        for (int i = 0; i < 3; ++i)
            if (c[i] < 0.0f || c[i] > max)
                fail_at(key, "'" + std::string(key) + "' in " + context_ + " must have components in [0, " +
                                 format(max) + "]");
        return c;
    }

    std::string string(const char* key, const char* fallback = nullptr) const {
        const toml::node* n = find(key);
        if (!n) {
            if (fallback) return fallback;
            require(key);
        }
        if (!n->is_string())
            fail(*n, "'" + std::string(key) + "' in " + context_ + " must be a string, not " + type_name(*n));
        return n->as_string()->get();
    }

    // One of E's names (names.h).
    template <class E>
    E choice(const char* key, E fallback) const {
        if (!has(key)) return fallback;
        const std::string s = string(key);
        if (const std::optional<E> e = from_name<E>(s)) return *e;
        fail_at(key, "'" + std::string(key) + "' in " + context_ + " must be one of " + name_list<E>("\"") +
                         ", not \"" + s + "\"");
    }

    bool boolean(const char* key, bool fallback) const {
        const toml::node* n = find(key);
        if (!n) return fallback;
        if (!n->is_boolean())
            fail(*n, "'" + std::string(key) + "' in " + context_ + " must be true or false, not " + type_name(*n));
        return n->as_boolean()->get();
    }

    static std::string type_name(const toml::node& n) {
        switch (n.type()) {
            case toml::node_type::string:
                return "a string";
            case toml::node_type::integer:
                return "an integer";
            case toml::node_type::floating_point:
                return "a float";
            case toml::node_type::boolean:
                return "a boolean";
            case toml::node_type::array:
                return "an array";
            case toml::node_type::table:
                return "a table";
            default:
                return "a date or time";
        }
    }
    static std::string format(double v) {
        std::ostringstream s;
        s << v;
        return s.str();
    }

private:
    const toml::table& table_;
    std::string context_;
    const std::string& file_;
};

const toml::table& as_table(const toml::node& n, const std::string& what, const std::string& file) {
    if (const toml::table* t = n.as_table()) return *t;
    throw InputError({file, int(n.source().begin.line), int(n.source().begin.column)}, what + " must be a table");
}

// [[name]] arrays of tables: calls f(Reader) for each element.
template <class F>
void for_each_entry(const toml::table& root, const char* name, const std::string& file, F f) {
    const toml::node* n = root.get(name);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables())
        throw InputError({file, int(n->source().begin.line), int(n->source().begin.column)},
                         std::string("'") + name + "' must be written as [[" + name + "]] entries");
    for (const toml::node& e : *a) f(Reader(*e.as_table(), std::string("[[") + name + "]]", file));
}

void read_camera(const Reader& r, Scene& scene, const SceneSettings& settings) {
    r.check_keys(
        {"type", "position", "look_at", "up", "fov", "focal_distance", "view_height", "aperture", "focus_distance"});
    CameraSettings& c = scene.camera;
    c.projection = r.choice("type", c.projection);
    c.position = r.vec3("position", c.position);
    c.look_at = r.vec3("look_at", c.look_at);
    c.up = r.has("up") ? r.direction("up") : c.up;
    // The view direction in double: look_at - position may overflow a float.
    const glm::dvec3 view_d = glm::dvec3(c.look_at) - glm::dvec3(c.position);
    if (view_d == glm::dvec3(0.0))
        r.fail_at(r.has("look_at") ? "look_at" : "position",
                  "'look_at' equals 'position' in [camera]: the camera has no viewing direction");
    if (!std::isfinite(float(glm::length(view_d))))
        r.fail_at(r.has("look_at") ? "look_at" : "position",
                  "'look_at' is too far from 'position' in [camera]: their distance overflows 32-bit floats");
    const glm::vec3 view(view_d);
    if (!(glm::length(glm::cross(unit_vector(view), unit_vector(c.up))) > 1e-6f))
        r.fail_at(r.has("up") ? "up" : "look_at",
                  "'up' in [camera] is parallel to the viewing direction (look_at - position); choose any up vector "
                  "not parallel to it");
    if (r.has("fov") && r.has("focal_distance"))
        r.fail_at("focal_distance", "[camera] takes 'fov' or 'focal_distance', not both");
    if (r.has("fov")) {
        c.fov = r.positive("fov");
        if (c.fov >= 180.0f) r.fail_at("fov", "'fov' in [camera] must be below 180 degrees");
    } else if (r.has("focal_distance")) {
        c.fov = fov_from_focal_distance(r.positive("focal_distance"), settings.height);
    }
    c.view_height = r.non_negative("view_height", 0.0f);
    c.aperture = r.non_negative("aperture", 0.0f);
    c.focus_distance = r.has("focus_distance") ? r.positive("focus_distance") : 0.0f;
    if (c.projection == Projection::Orthographic && c.aperture > 0.0f)
        r.fail_at("aperture",
                  "an orthographic [camera] has no lens: 'aperture' needs type = \"perspective\" (or remove it)");
}

void read_render(const Reader& r, SceneSettings& s, glm::vec3& background) {
    std::vector<const char*> keys;
    for (const IntegerSetting& row : integer_settings())
        if (row.key) keys.push_back(row.key);
    for (const RealSetting& row : real_settings())
        if (row.key) keys.push_back(row.key);
    keys.insert(keys.end(),
                {"background", "white", "gamma", "light_strategy", "transmissive_shadows", "sampler", "integrator"});
    r.check_keys(keys);
    // The numbers: io/setting_table.h's rows, their ranges shared with the command line.
    for (const IntegerSetting& row : integer_settings())
        if (row.key) row.set(s, r.integer(row.key, row.get(s), row.min, row.max));
    for (const RealSetting& row : real_settings())
        if (row.key && r.has(row.key)) {
            const float v = r.real(row.key);
            if (!admits(row, v))
                r.fail_at(row.key, "'" + std::string(row.key) + "' in [render] must be in " + range_text(row) +
                                       ", not " + Reader::format(double(v)));
            row.set(s, v);
        }
    s.integrator = r.choice("integrator", s.integrator);
    s.light_strategy = r.choice("light_strategy", s.light_strategy);
    s.sampler = r.choice("sampler", s.sampler);
    if (s.time > 0.0f && s.error > 0.0f)
        r.fail_at("error", "'time' and 'error' in [render]: give a time budget or an error target, not both");
    if (const std::string conflict = settings_conflict(s); !conflict.empty())
        r.fail_at("noise", "'noise' in [render]: " + conflict + "; add sampler = \"sobol\" (or \"random\")");
    s.transmissive_shadows = r.boolean("transmissive_shadows", s.transmissive_shadows);
    background = r.vec3("background", background);
    for (int i = 0; i < 3; ++i)
        if (background[i] < 0.0f) r.fail_at("background", "'background' in [render] must not be negative");
    s.white = r.positive("white", s.white);
    s.gamma = r.positive("gamma", s.gamma);
    s.noise_floor = one_step_radiance(s.white, s.gamma);
}

std::uint32_t material_ref(const Reader& r, const std::map<std::string, std::uint32_t>& names) {
    const std::string name = r.string("material");
    const auto it = names.find(name);
    if (it != names.end()) return it->second;
    std::string list;
    std::vector<std::string> known;
    for (const auto& [n, i] : names) {
        list += (list.empty() ? "" : ", ") + n;
        known.push_back(n);
    }
    if (list.empty())
        r.fail_at("material", "unknown material '" + name + "': no materials are defined (add a [materials] table)");
    const std::string near = nearest(name, known);
    r.fail_at("material", "unknown material '" + name + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                              "; defined: " + list);
}

}  // namespace

// Image files already loaded as textures, by canonical path.
using TextureFiles = std::map<std::string, std::shared_ptr<const TextureImage>>;

// What the loader keeps across [materials] entries for their textures.
struct TextureContext {
    Scene& scene;
    const std::filesystem::path& folder;  // image paths are relative to the scene's folder
    TextureFiles& files;
    const std::atomic<bool>* cancel;
};

// An image file (relative to folder) as a texture's picture, read once
// however many textures show it; where: the key that names it.
std::shared_ptr<const TextureImage> image_file(const std::filesystem::path& folder, const std::string& file,
                                               const FileLoc& where, TextureContext& tc) {
    const std::filesystem::path p =
        std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : folder / file;
    std::error_code ec;
    std::string canonical = std::filesystem::weakly_canonical(p, ec).string();
    if (ec) canonical = p.string();
    std::shared_ptr<const TextureImage>& image = tc.files[canonical];
    if (!image) image = load_texture_image(p.string(), where, tc.cancel);
    return image;
}

// A colour key of a material or an area light: [r, g, b] in [0, max], or a
// texture in its place (an inline table: texture = "checker" with scale, a,
// b in [0, 1]; texture = "image" with file), which is added to
// scene.textures and its index returned in texture (else -1; fallback is
// returned then).
glm::vec3 read_albedo(const Reader& r, const char* key, glm::vec3 fallback, TextureContext& tc, std::int32_t& texture,
                      float max = 1.0f) {
    texture = -1;
    const toml::node* n = r.find(key);
    if (!n || !n->is_table()) return r.color(key, fallback, max);
    const FileLoc where = r.loc();  // t reads its file name from here
    const Reader t(*n->as_table(), "the texture of '" + std::string(key) + "'", where.file);
    Texture tex;
    const std::string kind = t.string("texture");
    if (kind == "checker") {
        t.check_keys({"texture", "scale", "a", "b"});
        tex.kind = Texture::Kind::Checker;
        tex.scale = t.positive("scale", 1.0f);
        tex.a = t.color("a", tex.a, 1.0f);
        tex.b = t.color("b", tex.b, 1.0f);
    } else if (kind == "image") {
        t.check_keys({"texture", "file"});
        tex.kind = Texture::Kind::Image;
        tex.image = image_file(tc.folder, t.string("file"), t.loc(t.require("file")), tc);
    } else {
        t.fail_at("texture", "'texture' must be \"checker\" or \"image\", not \"" + kind + "\"");
    }
    texture = std::int32_t(tc.scene.textures.size());
    tc.scene.textures.push_back(std::move(tex));
    return fallback;
}

// One entry of [materials].
Material read_material(const Reader& r, const std::string& name, TextureContext& tc) {
    Material m;
    m.name = name;
    m.kind = r.choice("type", m.kind);
    switch (m.kind) {
        case MaterialKind::Diffuse:
            r.check_keys({"type", "albedo"});
            m.color = read_albedo(r, "albedo", m.color, tc, m.texture);
            break;
        case MaterialKind::Reflective:
            r.check_keys({"type", "tint", "roughness"});
            m.color = read_albedo(r, "tint", glm::vec3(1.0f), tc, m.texture);
            m.roughness = r.fraction("roughness", 0.0f);
            break;
        case MaterialKind::Dielectric:
            r.check_keys({"type", "ior", "absorption", "priority", "roughness"});
            m.ior = r.positive("ior");
            m.roughness = r.fraction("roughness", 0.0f);
            m.absorption = r.color("absorption", glm::vec3(0.0f), 1e30f);
            m.priority = int(r.integer("priority", 0, 0, 1000000));
            break;
    }
    return m;
}

// [[light]]: a point light by default, or an area light ("rect", "sphere")
// whose surface becomes an object of the scene.
void read_light(const Reader& r, Scene& scene, TextureContext& tc) {
    const LightType type = r.choice("type", LightType::Point);
    if (type == LightType::Point) {
        r.check_keys({"type", "position", "intensity", "color"});
        PointLight l;
        l.position = r.vec3("position");
        l.intensity = r.non_negative("intensity", PointLight{}.intensity);
        if (const toml::node* n = r.find("color"); n && n->is_table())
            r.fail(*n, "a point light has no surface for a texture: give 'color' as [r, g, b]");
        l.color = r.color("color", glm::vec3(1.0f), 1e30f);
        const glm::vec3 e = l.intensity * l.color;  // what the renderer multiplies, as area lights' radiance x color
        if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.z))
            r.fail_at("intensity", "'intensity' x 'color' in [[light]] overflows 32-bit floats");
        scene.point_lights.push_back(l);
        return;
    }
    std::int32_t texture = -1;
    auto emitted = [&] {
        const float radiance = r.non_negative("radiance", 1.0f);
        const glm::vec3 e = radiance * read_albedo(r, "color", glm::vec3(1.0f), tc, texture, 1e30f);
        if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.z))
            r.fail_at("radiance", "'radiance' x 'color' in [[light]] overflows 32-bit floats");
        return e;
    };
    if (type == LightType::Sphere) {
        r.check_keys({"type", "center", "radius", "radiance", "color"});
        const Sphere s(r.vec3("center"), r.positive("radius"));
        scene.add_light(s, emitted());
        scene.area_lights.back().texture = texture;
        return;
    }
    r.check_keys({"type", "corner", "edge1", "edge2", "radiance", "color", "two_sided"});
    const glm::vec3 corner = r.vec3("corner"), e1 = r.direction("edge1"), e2 = r.direction("edge2");
    // Perpendicular within 1e-6 relative (the solid-angle sampler needs a
    // rectangle); in double, so that the check itself cannot overflow.
    const glm::dvec3 a(e1), b(e2);
    const double la = glm::length(a), lb = glm::length(b);
    if (!(std::abs(glm::dot(a, b)) <= 1e-6 * la * lb))
        r.fail_at("edge2",
                  "'edge1' and 'edge2' in [[light]] must be perpendicular (a rectangle), within 1e-6 relative; "
                  "the angle between them is " +
                      Reader::format(std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0)) * 180.0 /
                                     3.14159265358979) +
                      " degrees");
    if (!std::isfinite(float(la * lb)) || !(float(la * lb) > 0.0f))
        r.fail_at("edge2", "the rectangle of [[light]] has an area outside the 32-bit float range");
    const glm::vec3 far = corner + e1 + e2;
    if (!std::isfinite(far.x) || !std::isfinite(far.y) || !std::isfinite(far.z))
        r.fail_at("edge2", "the rectangle of [[light]] reaches beyond the 32-bit float range");
    scene.add_light(Rect(corner, e1, e2), emitted(), r.boolean("two_sided", false));
    scene.area_lights.back().texture = texture;
}

// One material of an OBJ's .mtl as ours (scenes/README.md states each
// rule): transparent (d < 1) is glass of index Ni (1.5 without one);
// metallic (Pm >= 0.5) is a conductor tinted by Kd or map_Kd; a black Kd
// with a non-black Ks and no map_Kd is a conductor tinted by Ks; anything
// else is diffuse, of albedo map_Kd, else Kd. Roughness is Pr, else from
// Ns as Blender's OBJ importer reads it, 1 - sqrt(Ns / 1000); without
// either the surface is smooth.
Material from_mtl(const MtlMaterial& m, TextureContext& tc) {
    Material out;
    out.name = m.name + " (" + m.at.file + ")";
    const float roughness = m.pr >= 0.0f   ? m.pr
                            : m.ns >= 0.0f ? 1.0f - std::sqrt(std::min(m.ns, 1000.0f) / 1000.0f)
                                           : 0.0f;
    auto map = [&] {
        Texture t;
        t.kind = Texture::Kind::Image;
        t.image = image_file(std::filesystem::path(m.at.file).parent_path(), m.map_kd, m.map_kd_at, tc);
        out.texture = std::int32_t(tc.scene.textures.size());
        tc.scene.textures.push_back(std::move(t));
    };
    if (m.d < 1.0f) {
        out.kind = MaterialKind::Dielectric;
        out.ior = m.ni > 0.0f ? m.ni : 1.5f;
        out.roughness = roughness;
    } else if (m.pm >= 0.5f || (m.ks != glm::vec3(0.0f) && m.kd == glm::vec3(0.0f) && m.map_kd.empty())) {
        out.kind = MaterialKind::Reflective;
        out.color = m.pm >= 0.5f ? m.kd : m.ks;
        out.roughness = roughness;
        if (m.pm >= 0.5f && !m.map_kd.empty()) map();
    } else {
        out.kind = MaterialKind::Diffuse;
        out.color = m.kd;
        if (!m.map_kd.empty()) map();
    }
    return out;
}

// Meshes already loaded, by canonical path (and whether their .mtl was
// read): each file is read once, however many [[mesh]] entries place it.
struct MeshFile {
    std::shared_ptr<TriangleMesh> mesh;
    std::vector<std::uint32_t> slots;  // materials = "mtl": the scene's material of each slot from 1 (slots[0] unused)
    std::size_t unnamed = 0;           // materials = "mtl": triangles before any usemtl
};
using MeshFiles = std::map<std::string, MeshFile>;

// One [[mesh]] entry: its OBJ file (relative to the scene's folder) placed.
std::unique_ptr<MeshInstance> read_mesh(const Reader& r, MeshFiles& meshes,
                                        const std::map<std::string, std::uint32_t>& names, TextureContext& tc,
                                        std::vector<Warning>& warnings) {
    r.check_keys({"file", "material", "materials", "scale", "rotate", "translate", "smooth", "flip_normals"});
    const std::string file = r.string("file");
    const std::filesystem::path p =
        std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : tc.folder / file;
    const bool mtl = r.find("materials") != nullptr;
    if (mtl && r.string("materials") != "mtl")
        r.fail_at("materials",
                  "'materials' can only be \"mtl\" (the OBJ's own .mtl files), not \"" + r.string("materials") + "\"");
    std::error_code ec;
    std::string key = std::filesystem::weakly_canonical(p, ec).string();
    if (ec) key = p.string();
    MeshFile& entry = meshes[key + (mtl ? "\n.mtl" : "")];
    if (!entry.mesh && !mtl) entry.mesh = load_obj(p.string(), r.loc(r.require("file")), tc.cancel);
    if (!entry.mesh && mtl) {
        ObjMaterials read;
        entry.mesh = load_obj(p.string(), r.loc(r.require("file")), tc.cancel, &read);
        warnings.insert(warnings.end(), read.warnings.begin(), read.warnings.end());
        entry.slots.push_back(0);
        for (const MtlMaterial& m : read.materials) {
            entry.slots.push_back(std::uint32_t(tc.scene.materials.size()));
            tc.scene.materials.push_back(from_mtl(m, tc));
        }
        entry.unnamed = std::size_t(
            std::count(entry.mesh->triangle_material.begin(), entry.mesh->triangle_material.end(), std::uint16_t(0)));
    }
    const std::shared_ptr<TriangleMesh>& mesh = entry.mesh;
    Placement place;
    if (const toml::node* n = r.find("scale")) {
        if (n->is_number())
            place.scale = glm::dvec3(r.real(*n, "scale"));
        else
            place.scale = glm::dvec3(r.vec3(*n, "scale"));
        for (int i = 0; i < 3; ++i)
            if (place.scale[i] == 0.0) r.fail(*n, "'scale' in [[mesh]] must be non-zero in every component");
    }
    place.rotate = glm::dvec3(r.vec3("rotate", glm::vec3(0.0f)));
    place.translate = glm::dvec3(r.vec3("translate", glm::vec3(0.0f)));
    const bool smooth = r.boolean("smooth", false);
    if (smooth && mesh->normals.empty()) mesh->compute_normals();
    auto instance = std::make_unique<MeshInstance>(mesh, place, smooth, r.boolean("flip_normals", false));
    const Aabb b = instance->bounds();
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(b.lo[i]) || !std::isfinite(b.hi[i]))
            r.fail("the placed mesh of [[mesh]] reaches beyond the 32-bit float range");
    if (!mtl) {
        instance->material = material_ref(r, names);
        return instance;
    }
    std::vector<std::uint32_t> slots = entry.slots;
    if (r.find("material")) {
        slots[0] = material_ref(r, names);
    } else if (entry.unnamed > 0) {
        r.fail_at("file", std::to_string(entry.unnamed) + " triangle" + (entry.unnamed == 1 ? "" : "s") + " of " +
                              p.string() + " come before any usemtl: give this [[mesh]] a 'material' for them");
    } else {
        slots[0] = slots.size() > 1 ? slots[1] : 0;  // no triangle takes it
    }
    instance->material = slots[0];
    instance->set_slot_materials(std::move(slots));
    return instance;
}

// One [[random_spheres]] entry; generated: the spheres of the entries so far.
RandomSpheres read_random_spheres(const Reader& r, const std::map<std::string, std::uint32_t>& names,
                                  std::int64_t& generated) {
    r.check_keys({"count", "seed", "min", "max", "radius", "material"});
    RandomSpheres g;
    g.count = int(r.integer("count", 0, 0, max_random_spheres));
    generated += g.count;
    if (generated > max_random_spheres)
        r.fail_at("count", "the [[random_spheres]] entries make more than " + std::to_string(max_random_spheres) +
                               " spheres in all");
    g.seed = std::uint32_t(r.integer("seed", 0, 0, UINT32_MAX));
    g.lo = r.vec3("min");
    g.hi = r.vec3("max");
    for (int i = 0; i < 3; ++i)
        if (!(g.lo[i] < g.hi[i])) r.fail_at("max", "'max' in [[random_spheres]] must exceed 'min' in every component");
    g.radius = r.positive("radius");
    g.material = material_ref(r, names);
    return g;
}

SceneFile parse_scene(std::string_view text, const std::string& source, const std::atomic<bool>* cancel) {
    check_toml_depth(text, source);
    toml::table root;
    try {
        root = toml::parse(text, source);
    } catch (const toml::parse_error& e) {
        throw InputError({source, int(e.source().begin.line), int(e.source().begin.column)},
                         "syntax error: " + std::string(e.description()));
    }
    SceneFile file;
    Scene& scene = file.scene;
    scene.name = std::filesystem::path(source).stem().string();
    const Reader top(root, "the scene file", source);
    top.check_keys(
        {"camera", "render", "materials", "sphere", "plane", "light", "random_spheres", "mesh", "environment"});

    // [render] first: focal_distance in [camera] depends on the height.
    if (const toml::node* n = root.get("render"))
        read_render(Reader(as_table(*n, "[render]", source), "[render]", source), file.render, scene.background);
    if (const toml::node* n = root.get("camera"))
        read_camera(Reader(as_table(*n, "[camera]", source), "[camera]", source), scene, file.render);

    if (const toml::node* n = root.get("environment")) {
        const Reader r(as_table(*n, "[environment]", source), "[environment]", source);
        r.check_keys({"file", "strength", "rotate"});
        if (const toml::node* render = root.get("render");
            render && render->is_table() && render->as_table()->contains("background"))
            r.fail("[environment] gives the light of every direction: remove 'background' from [render]");
        const std::string file = r.string("file");
        const std::filesystem::path p = std::filesystem::path(file).is_absolute()
                                            ? std::filesystem::path(file)
                                            : std::filesystem::path(source).parent_path() / file;
        std::shared_ptr<const TextureImage> image;
        std::string ext = p.extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        if (ext == ".exr" || ext == ".pfm") {
            Image im;
            try {
                im = read_linear_image(p.string(), cancel, std::uint64_t(max_texture_texels) * 12);
            } catch (const InputError& e) {
                r.fail_at("file", "the environment " + p.string() + ": " + e.message());
            }
            auto t = std::make_shared<TextureImage>();
            t->path = p.string();
            t->width = im.width;
            t->height = im.height;
            t->texels = std::move(im.pixels);
            image = t;
        } else {
            image = load_texture_image(p.string(), r.loc(r.require("file")), cancel);
        }
        for (const glm::vec3& c : image->texels)
            if (!(c.x >= 0.0f && c.y >= 0.0f && c.z >= 0.0f) || !std::isfinite(c.x + c.y + c.z))
                r.fail_at("file", "the environment " + p.string() + " holds a negative, infinite or NaN texel");
        scene.environment = std::make_shared<Environment>(image, r.positive("strength", 1.0f), r.real("rotate", 0.0f));
    }

    std::map<std::string, std::uint32_t> names;
    const std::filesystem::path folder = std::filesystem::path(source).parent_path();
    TextureFiles texture_files;
    TextureContext textures{scene, folder, texture_files, cancel};
    if (const toml::node* n = root.get("materials")) {
        for (auto&& [key, node] : as_table(*n, "[materials]", source)) {
            const std::string name(key.str());
            const Reader r(as_table(node, "material '" + name + "'", source), "material '" + name + "'", source);
            names[name] = std::uint32_t(scene.materials.size());
            scene.materials.push_back(read_material(r, name, textures));
        }
    }

    for_each_entry(root, "sphere", source, [&](const Reader& r) {
        r.check_keys({"center", "radius", "material"});
        auto s = std::make_unique<Sphere>(r.vec3("center"), r.positive("radius"));
        s->material = material_ref(r, names);
        scene.add(std::move(s));
    });
    for_each_entry(root, "plane", source, [&](const Reader& r) {
        r.check_keys({"point", "normal", "material"});
        auto p = std::make_unique<Plane>(r.vec3("point"), r.direction("normal"));
        p->material = material_ref(r, names);
        scene.add(std::move(p));
    });
    for_each_entry(root, "light", source, [&](const Reader& r) { read_light(r, scene, textures); });
    MeshFiles meshes;
    for_each_entry(root, "mesh", source,
                   [&](const Reader& r) { scene.add(read_mesh(r, meshes, names, textures, file.warnings)); });
    std::int64_t generated = 0;
    for_each_entry(root, "random_spheres", source,
                   [&](const Reader& r) { scene.random_spheres.push_back(read_random_spheres(r, names, generated)); });
    return file;
}

SceneFile load_scene(const std::string& path, const std::atomic<bool>* cancel) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)
        throw InputError({path}, "cannot read the scene file: " + ec.message());
    if (!fs::exists(st)) throw InputError({path}, "no such scene file");
    if (fs::is_directory(st)) throw InputError({path}, "is a folder, not a scene file");
    if (!fs::is_regular_file(st)) throw InputError({path}, "is not a regular file (a FIFO, socket or device)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError({path}, std::string("cannot read the scene file: ") + std::strerror(errno));
    std::ostringstream text;
    text << in.rdbuf();
    return parse_scene(text.str(), path, cancel);
}

}  // namespace rt
