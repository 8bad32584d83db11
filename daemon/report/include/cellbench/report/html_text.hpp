#pragma once

#include <string>
#include <string_view>

namespace cellbench::report {

/// Text made safe for HTML element content and quoted attribute values: & < > " ' escaped.
[[nodiscard]] std::string html_escape(std::string_view text);

/// A number for the page, locale-independent (std::to_chars): `decimals` digits after the point,
/// "-" for NaN or infinity, no "-0".
[[nodiscard]] std::string fixed(double value, int decimals);

/// A number for a person: integers as they are, |v| < 1e-3 (not 0) in e-notation with 3
/// significant digits, else 4 decimals. Locale-independent.
[[nodiscard]] std::string readable(double value);

}  // namespace cellbench::report
