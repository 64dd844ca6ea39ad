#pragma once
// The known word nearest a mistyped one, for "did you mean" in messages
// (options, scene keys, materials, scene names).
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

namespace rt {

// Levenshtein distance: the fewest insertions, deletions and substitutions
// that turn a into b.
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
            diag = up;
        }
    }
    return row[b.size()];
}

// The word of known nearest to word, when at most max_distance edits away
// (and fewer than word's length: "x" suggests nothing); else empty.
inline std::string nearest(const std::string& word, const std::vector<std::string>& known,
                           std::size_t max_distance = 3) {
    std::string best;
    std::size_t best_d = max_distance + 1;
    for (const std::string& k : known) {
        const std::size_t d = edit_distance(word, k);
        if (d < best_d && d < std::max<std::size_t>(word.size(), 2)) {
            best_d = d;
            best = k;
        }
    }
    return best;
}

}  // namespace rt
