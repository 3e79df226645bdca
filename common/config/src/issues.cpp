#include "evfuse/config/issues.hpp"

#include <sstream>

namespace evfuse::config {

void require_positive(Issues& issues, const std::string& key, double value) {
  if (!(value > 0)) {
    std::ostringstream os;
    os << "expected a value > 0, got " << value;
    issues.push_back({key, os.str()});
  }
}

void require_range(Issues& issues, const std::string& key, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream os;
    os << "expected a value in [" << lo << ", " << hi << "], got " << value;
    issues.push_back({key, os.str()});
  }
}

void require_one_of(Issues& issues, const std::string& key, const std::string& value,
                    const std::vector<std::string>& allowed) {
  for (const auto& a : allowed) {
    if (a == value) return;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  issues.push_back({key, "expected one of {" + list + "}, got '" + value + "'"});
}

}  // namespace evfuse::config
