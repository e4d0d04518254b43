#ifndef ROOMCAT_CLIENT_PARSE_NUMBER_H_
#define ROOMCAT_CLIENT_PARSE_NUMBER_H_

// Command-line numbers: the whole argument must be the number ("12x", "",
// " 3", "3 " and out-of-range values are refused, for integers and floating
// values alike); floating values must be finite.

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <type_traits>

namespace roomcat::client {

template <typename T>
bool ParseNumber(const std::string& s, T* out) {
  if constexpr (std::is_floating_point_v<T>) {
    // strtod would skip leading blanks; from_chars (integers) does not.
    if (s.empty() || std::isspace(static_cast<unsigned char>(s.front()))) return false;
    char* end = nullptr;
    *out = static_cast<T>(std::strtod(s.c_str(), &end));
    return !s.empty() && end == s.c_str() + s.size() && std::isfinite(*out);
  } else {
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
    return !s.empty() && ec == std::errc() && p == s.data() + s.size();
  }
}

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_PARSE_NUMBER_H_
