// The core's folders are layers (ARCHITECTURE.md): a file includes only its
// own folder and the folders below it, every project include names its
// folder, nothing in the core includes SFML or the app, and no two files
// include each other through any chain.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "helpers.h"

namespace {

namespace fs = std::filesystem;

// Lowest first. A folder may include itself and those before it.
const std::vector<std::string> layers = {"base",  "math",        "bvh",    "geometry", "sampling",
                                         "scene", "integrators", "render", "io"};

int layer_of(const std::string& folder) {
    const auto it = std::find(layers.begin(), layers.end(), folder);
    return it == layers.end() ? -1 : int(it - layers.begin());
}

// A core file's path under Raytracer/core ("scene/scene.h") and its text.
using Sources = std::map<std::string, std::string>;

// The includes of a file's text, in order: ('<' or '"', the name). (Not
// std::regex: GCC 12 warns inside it under the sanitizers' -O2, and CI
// builds with warnings as errors.)
std::vector<std::pair<char, std::string>> includes(const std::string& text) {
    std::vector<std::pair<char, std::string>> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        std::size_t i = line.find_first_not_of(" \t");
        if (i == std::string::npos || line[i] != '#') continue;
        i = line.find_first_not_of(" \t", i + 1);
        if (i == std::string::npos || line.compare(i, 7, "include") != 0) continue;
        i = line.find_first_not_of(" \t", i + 7);
        if (i == std::string::npos || (line[i] != '<' && line[i] != '"')) continue;
        const char close = line[i] == '<' ? '>' : '"';
        const std::size_t end = line.find(close, i + 1);
        if (end == std::string::npos) continue;
        out.push_back({line[i], line.substr(i + 1, end - i - 1)});
    }
    return out;
}

// Every breach of the rule, one line each ("bvh/bvh.h includes scene/scene.h").
std::vector<std::string> breaches(const Sources& files) {
    std::vector<std::string> out;
    std::map<std::string, std::vector<std::string>> edges;
    for (const auto& [path, text] : files) {
        const std::string folder = path.substr(0, path.find('/'));
        const int own = layer_of(folder);
        if (own < 0) out.push_back(path + " is in no layer");
        for (const auto& [open, target] : includes(text)) {
            if (open == '<') {
                if (target.rfind("SFML/", 0) == 0) out.push_back(path + " includes SFML (<" + target + ">)");
                continue;
            }
            const auto slash = target.find('/');
            if (slash == std::string::npos) {
                out.push_back(path + " includes \"" + target + "\" without its folder");
                continue;
            }
            const int theirs = layer_of(target.substr(0, slash));
            if (theirs < 0)
                out.push_back(path + " includes " + target + ", which is in no layer of the core");
            else if (theirs > own)
                out.push_back(path + " includes " + target + ", a layer above its own");
            if (files.count(target))
                edges[path].push_back(target);
            else
                out.push_back(path + " includes " + target + ", which does not exist");
        }
    }
    // Cycles, by depth-first search: a file met again while still open.
    std::map<std::string, int> state;  // 0 new, 1 open, 2 done
    std::vector<std::string> chain;
    auto visit = [&](auto& self, const std::string& f) -> void {
        state[f] = 1;
        chain.push_back(f);
        for (const std::string& g : edges[f]) {
            if (state[g] == 1) {
                std::string c;
                for (auto it = std::find(chain.begin(), chain.end(), g); it != chain.end(); ++it) c += *it + " -> ";
                out.push_back("cycle: " + c + g);
            } else if (state[g] == 0) {
                self(self, g);
            }
        }
        chain.pop_back();
        state[f] = 2;
    };
    for (const auto& entry : files)
        if (state[entry.first] == 0) visit(visit, entry.first);
    return out;
}

Sources core_sources() {
    Sources files;
    const fs::path root = rt::test::source_path("Raytracer/core");
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        if (!e.is_regular_file()) continue;
        const std::string ext = e.path().extension().string();
        if (ext != ".h" && ext != ".cpp") continue;
        std::ifstream in(e.path());
        files[fs::relative(e.path(), root).generic_string()] = {std::istreambuf_iterator<char>(in), {}};
    }
    return files;
}

}  // namespace

TEST(Layers, EveryCoreIncludeRunsDownward) {
    const Sources files = core_sources();
    ASSERT_GT(files.size(), 40u) << "the core was not found under " << rt::test::source_path("Raytracer/core");
    std::set<std::string> seen;
    for (const auto& entry : files) seen.insert(entry.first.substr(0, entry.first.find('/')));
    EXPECT_EQ(seen, std::set<std::string>(layers.begin(), layers.end()))
        << "every layer has files, and only layers are folders";
    const std::vector<std::string> found = breaches(files);
    std::string all;
    for (const std::string& b : found) all += "  " + b + "\n";
    EXPECT_TRUE(found.empty()) << found.size() << " breaches of the layer rule:\n" << all;
}

// The checker itself finds each kind of breach (so the test above could fail).
TEST(Layers, TheCheckFindsEachKindOfBreach) {
    const Sources bad = {
        {"base/a.h", "#include \"scene/s.h\"\n"},   // upward
        {"scene/s.h", "#include \"scene/t.h\"\n"},  // cycle s -> t -> s
        {"scene/t.h", "#include \"scene/s.h\"\n#include <SFML/Window.hpp>\n"},
        {"math/m.h", "#include \"m2.h\"\n#include \"app/window.h\"\n"},  // no folder; not a layer
    };
    const std::vector<std::string> found = breaches(bad);
    auto has = [&](const std::string& part) {
        return std::any_of(found.begin(), found.end(),
                           [&](const std::string& b) { return b.find(part) != std::string::npos; });
    };
    EXPECT_TRUE(has("base/a.h includes scene/s.h, a layer above its own"));
    EXPECT_TRUE(has("cycle: scene/s.h -> scene/t.h -> scene/s.h"));
    EXPECT_TRUE(has("scene/t.h includes SFML"));
    EXPECT_TRUE(has("math/m.h includes \"m2.h\" without its folder"));
    EXPECT_TRUE(has("math/m.h includes app/window.h, which is in no layer"));
    const Sources good = {{"base/a.h", ""}, {"math/b.h", "#include \"base/a.h\"\n#include <vector>\n"}};
    EXPECT_TRUE(breaches(good).empty());
}
