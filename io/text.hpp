// Numbers and counts in messages as a person writes them: "0.5 s" (not "0.500000 s"),
// "60 fps" (not "60.000003 fps"), "1 take" and "2 takes".
#pragma once

#include <cstddef>
#include <string>

namespace gesturecl::io {

// Up to four significant digits, no trailing zeros; from 1000 to a million as whole numbers,
// beyond in exponent form (2.5e+07).
std::string number(double v);

// "1 take", "3 takes"; plural defaults to singular + "s".
std::string count(long long n, const std::string& singular, const std::string& plural = "");

// A library's message without its tag: "[json.exception.type_error.302] type must be string, but
// is number" -> "type must be string, but is number".
std::string untagged(const std::string& what);

// Text from the input quoted in a message, shortened when long: up to `max` characters as
// they are, else the first 40, "...", and how long it was ("zzzz...zzz (100000 characters)").
// A 100 kB key is named, not echoed whole.
std::string shortened(const std::string& text, std::size_t max = 80);

}  // namespace gesturecl::io
