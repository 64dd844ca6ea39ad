#include "io/toml_depth.h"

#include "base/error.h"

namespace rt {

namespace {

bool bare_key_char(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

}  // namespace

void check_toml_depth(std::string_view text, const std::string& source) {
    int line = 1;
    std::size_t line_start = 0;
    auto fail = [&](std::size_t at, const std::string& what) {
        throw InputError({source, line, int(at - line_start) + 1}, what);
    };
    // A chain is a run of atoms (bare keys or quoted strings) joined by dots,
    // with blanks allowed around them. Only keys form long chains: a float
    // (1.5) or a date has one dot, so no valid value is refused.
    int parts = 0;
    bool after_atom = false, after_dot = false;
    int depth = 0;
    auto atom = [&](std::size_t at) {
        parts = after_dot ? parts + 1 : 1;
        if (parts > max_key_parts)
            fail(at, "a dotted key or table header of more than " + std::to_string(max_key_parts) + " parts");
        after_atom = true;
        after_dot = false;
    };
    const std::size_t n = text.size();
    for (std::size_t i = 0; i < n; ++i) {
        const char c = text[i];
        if (c == ' ' || c == '\t') continue;
        if (c == '\n') {
            ++line;
            line_start = i + 1;
        }
        if (c == '#') {  // a comment runs to the end of the line
            while (i + 1 < n && text[i + 1] != '\n') ++i;
            after_atom = after_dot = false;
            continue;
        }
        if (c == '"' || c == '\'') {
            const std::size_t start = i;
            const bool multi = text.substr(i, 3) == (c == '"' ? "\"\"\"" : "'''");
            i += multi ? 3 : 1;
            for (; i < n; ++i) {
                if (text[i] == '\\' && c == '"') {
                    ++i;  // an escaped character, a quote included
                } else if (text[i] == '\n') {
                    if (!multi) break;  // the parser reports the unterminated string
                    ++line;
                    line_start = i + 1;
                } else if (text[i] == c && (!multi || text.substr(i, 3) == (c == '"' ? "\"\"\"" : "'''"))) {
                    if (multi) i += 2;
                    break;
                }
            }
            atom(start);
            continue;
        }
        if (bare_key_char(c)) {
            atom(i);
            while (i + 1 < n && bare_key_char(text[i + 1])) ++i;
            continue;
        }
        if (c == '.' && after_atom) {
            after_atom = false;
            after_dot = true;
            continue;
        }
        after_atom = after_dot = false;
        if (c == '[' || c == '{') {
            if (++depth > max_bracket_depth)
                fail(i, "brackets nested more than " + std::to_string(max_bracket_depth) + " deep");
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
}

}  // namespace rt
