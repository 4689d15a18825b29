#include "fruitcover/core/text.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace fruitcover {

ParsedNumbers parseFiniteNumbers(std::string_view text) {
  ParsedNumbers result;
  std::istringstream stream{std::string(text)};
  std::string token;
  while (stream >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || !std::isfinite(v)) {
      result.bad_token = token;
      return result;
    }
    result.values.push_back(v);
  }
  return result;
}

}  // namespace fruitcover
