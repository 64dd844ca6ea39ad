#include "io/mtl.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>

#include <glm/common.hpp>

#include "io/input_file.h"

namespace rt {

namespace {

bool blank(char c) { return c == ' ' || c == '\t'; }

// A statement's words with their columns (1-based).
struct Word {
    std::string text;
    int column;
};

std::vector<Word> words_of(const std::string& line) {
    std::vector<Word> out;
    for (std::size_t i = 0; i < line.size();) {
        if (blank(line[i])) {
            ++i;
            continue;
        }
        const std::size_t j = std::min(line.find_first_of(" \t", i), line.size());
        out.push_back({line.substr(i, j - i), int(i) + 1});
        i = j;
    }
    return out;
}

std::string lower(std::string s) {
    for (char& c : s) c = char(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return s;
}

// Statements we read (ka, illum and tf are known and have no counterpart
// here, so they pass without a warning; ke is read to warn when non-zero).
bool known(const std::string& k) {
    static const char* const names[] = {"newmtl", "kd", "ks",     "ns", "pr",    "pm", "ni",
                                        "d",      "tr", "map_kd", "ka", "illum", "tf", "ke"};
    return std::find(std::begin(names), std::end(names), k) != std::end(names);
}

}  // namespace

std::vector<MtlMaterial> read_mtl(const std::string& path, const FileLoc& named_at, std::vector<Warning>& warnings,
                                  const std::atomic<bool>* cancel) {
    require_regular_file(path, named_at, "material");
    InputFile file(path, "the material file", cancel);

    std::vector<MtlMaterial> out;
    struct Unread {
        std::string keyword;
        FileLoc first;
        int count = 0;
    };
    std::map<std::string, Unread> unread;
    std::map<std::string, FileLoc> defined;
    bool skipping = false;  // inside a second definition of a name: its statements are dropped
    std::string line;
    int number = 0;
    while (next_line(file, line)) {
        ++number;
        if ((number & 0xfff) == 0 && cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled();
        if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        const std::vector<Word> w = words_of(line);
        if (w.empty()) continue;
        auto at = [&](const Word& word) { return FileLoc{path, number, word.column}; };
        const std::string key = lower(w[0].text);
        if (!known(key)) {
            Unread& u = unread[key];
            if (u.count++ == 0) u.keyword = w[0].text, u.first = at(w[0]);
            continue;
        }
        if (key == "newmtl") {
            if (w.size() != 2)
                throw InputError(at(w[0]), w.size() < 2 ? "newmtl needs a name"
                                                        : "a material name is one word (usemtl reads only its first)");
            const auto [it, fresh] = defined.emplace(w[1].text, at(w[1]));
            skipping = !fresh;
            if (skipping) {
                const FileLoc& first = it->second;
                warnings.push_back({at(w[1]), "material '" + w[1].text + "' is defined again; the first, on line " +
                                                  std::to_string(first.line) + ", is used"});
                continue;
            }
            out.push_back({});
            out.back().name = w[1].text;
            out.back().at = at(w[0]);
            continue;
        }
        if (out.empty() && !skipping)
            throw InputError(at(w[0]), "'" + w[0].text + "' before any newmtl: a statement belongs to a material");
        if (skipping) continue;
        MtlMaterial& m = out.back();
        // The k-th number of the statement, in [lo, hi].
        auto number_at = [&](std::size_t k, float lo, float hi, const char* range) {
            if (k >= w.size())
                throw InputError(at(w[0]), "'" + w[0].text + "' needs " + (k == 1 ? "a number" : "more numbers"));
            const std::string& t = w[k].text;
            float v = 0.0f;
            const auto [end, err] = std::from_chars(t.data(), t.data() + t.size(), v);
            if (err != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
                throw InputError(at(w[k]), "'" + t + "' is not a finite decimal number");
            if (v < lo || v > hi) throw InputError(at(w[k]), "'" + t + "' is out of range: " + w[0].text + range);
            return v;
        };
        const float big = 3.4e38f;
        if (key == "kd" || key == "ks" || key == "ka" || key == "ke" || key == "tf") {
            if (w.size() > 1 && (lower(w[1].text) == "spectral" || lower(w[1].text) == "xyz")) {
                if (key == "kd" || key == "ks")
                    throw InputError(at(w[1]), "only '" + w[0].text + " r g b' is read, not '" + w[1].text + "'");
                continue;
            }
            if (w.size() != 2 && w.size() != 4)
                throw InputError(at(w[0]), "'" + w[0].text + "' takes r g b (or one number for all three)");
            glm::vec3 c(number_at(1, 0.0f, big, " is a reflectance, >= 0"));
            if (w.size() == 4)
                c = {c.x, number_at(2, 0.0f, big, " is a reflectance, >= 0"),
                     number_at(3, 0.0f, big, " is a reflectance, >= 0")};
            if (key == "ke") {
                if (c != glm::vec3(0.0f))
                    warnings.push_back(
                        {at(w[0]), "'" + w[0].text + "' (emission) is not rendered: a mesh emits no light"});
                continue;
            }
            if (key != "kd" && key != "ks") continue;
            if (std::max({c.x, c.y, c.z}) > 1.0f) {
                warnings.push_back({at(w[0]), "'" + w[0].text +
                                                  "' above 1 is clamped to 1 (a surface that reflects "
                                                  "more than it receives would add energy)"});
                c = glm::min(c, glm::vec3(1.0f));
            }
            (key == "kd" ? m.kd : m.ks) = c;
            if (key == "kd") m.has_kd = true;
        } else if (key == "ns") {
            m.ns = number_at(1, 0.0f, big, " is a Phong exponent, >= 0");
        } else if (key == "pr") {
            m.pr = number_at(1, 0.0f, 1.0f, " is a roughness, in [0, 1]");
        } else if (key == "pm") {
            m.pm = number_at(1, 0.0f, 1.0f, " is a metallic fraction, in [0, 1]");
        } else if (key == "ni") {
            m.ni = number_at(1, 1e-3f, big, " is an index of refraction, > 0");
        } else if (key == "d" || key == "tr") {
            std::size_t k = 1;
            if (w.size() > 1 && lower(w[1].text) == "-halo") {
                warnings.push_back({at(w[1]), "'-halo' is not read; the dissolve is taken as a plain one"});
                k = 2;
            }
            const float v =
                number_at(k, 0.0f, 1.0f, key == "d" ? " is an opacity, in [0, 1]" : " is a transparency, in [0, 1]");
            m.d = key == "d" ? v : 1.0f - v;
        } else if (key == "map_kd") {
            if (w.size() < 2) throw InputError(at(w[0]), "'" + w[0].text + "' needs an image file");
            if (w[1].text[0] == '-') {
                // Options (-s, -o, -clamp, ... with their values) before the file:
                // the file is the last word.
                warnings.push_back({at(w[1]), "the options of '" + w[0].text + "' are not read; the image is '" +
                                                  w.back().text + "'"});
                m.map_kd = w.back().text;
                m.map_kd_at = at(w.back());
            } else {
                m.map_kd = line.substr(std::size_t(w[1].column - 1));  // a name may hold spaces
                while (!m.map_kd.empty() && blank(m.map_kd.back())) m.map_kd.pop_back();
                m.map_kd_at = at(w[1]);
            }
        }
    }
    file.check();
    std::vector<Unread> in_order;
    in_order.reserve(unread.size());
    for (const auto& [key, u] : unread) in_order.push_back(u);
    std::sort(in_order.begin(), in_order.end(), [](const Unread& a, const Unread& b) {
        return a.first.line != b.first.line ? a.first.line < b.first.line : a.first.column < b.first.column;
    });
    for (const Unread& u : in_order)
        warnings.push_back({u.first, "'" + u.keyword + "' is not read" +
                                         (u.count > 1 ? " (nor its " + std::to_string(u.count - 1) + " other use" +
                                                            (u.count > 2 ? "s" : "") + ")"
                                                      : std::string())});
    return out;
}

}  // namespace rt
