#pragma once
// Small text helpers shared by the options, the scenes' geometry messages and the writers.
#include <cstddef>
#include <string>

namespace cc::drivers {

// Shortest text that reads back to the same double ("800", "0.17", "1e-05", "nan", "inf").
std::string num(double v);
// Rounded text for messages ("2.653"): `digits` significant digits.
std::string approx(double v, int digits = 4);
// `s` as a TOML basic string, quotes included: ", \ and control characters escaped.
std::string toml_quote(const std::string& s);
// `s` with the five XML special characters written as entities (&amp; &lt; &gt; &quot; &apos;).
std::string escape_xml(const std::string& s);
// `text` broken into lines of at most `width` columns (longer words stay whole; a '\n' starts a new
// line), every line after the first indented by `indent` blanks, the first continuing at column
// `first_column`.
std::string wrap(const std::string& text, std::size_t width, std::size_t indent, std::size_t first_column = 0);

}  // namespace cc::drivers
