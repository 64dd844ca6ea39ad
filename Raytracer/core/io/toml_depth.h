#pragma once
// A guard run on scene text before the TOML parser sees it. The parser
// (toml++ 3.3) recurses once per part of a dotted key or table header, so a
// key of 50,000 parts (a 100 KB file) overflows the stack. Scenes need keys of
// at most two parts and three levels of brackets; the limits below are far
// above that and far below what the parser's stack can take.
#include <string>
#include <string_view>

namespace rt {

inline constexpr int max_key_parts = 8;       // parts of one dotted key or header, a.b.c = 3
inline constexpr int max_bracket_depth = 64;  // nesting of [ ] and { } (toml++ itself stops at 256)

// Throws InputError at the first key with more than max_key_parts parts or
// the first bracket nested deeper than max_bracket_depth. Strings and
// comments are skipped; everything else is left to the parser.
void check_toml_depth(std::string_view text, const std::string& source);

}  // namespace rt
