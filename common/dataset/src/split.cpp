#include "evfuse/dataset/split.hpp"

#include <charconv>
#include <cmath>

namespace evfuse::dataset {

namespace {

std::vector<std::string_view> split_on(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const std::size_t at = s.find(sep, start);
    out.push_back(
        s.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (at == std::string_view::npos) return out;
    start = at + 1;
  }
}

Result<Split> split_of(std::string_view name) {
  if (name == "train") return Split::kTrain;
  if (name == "val") return Split::kVal;
  if (name == "test") return Split::kTest;
  return Error{"'" + std::string(name) + "': expected train, val or test"};
}

Result<SplitPlan::Rule> parse_rule(std::string_view text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) {
    return Error{"'" + std::string(text) + "': expected SCENARIO:SPLIT=SHARE,..."};
  }
  SplitPlan::Rule rule{std::string(text.substr(0, colon)), {}};
  if (!is_scenario(rule.scenario)) {
    return Error{"'" + rule.scenario + "': expected a scenario: day, night-lit or night-dark"};
  }
  double sum = 0;
  for (std::string_view part : split_on(text.substr(colon + 1), ',')) {
    const std::size_t eq = part.find('=');
    if (eq == std::string_view::npos) {
      return Error{"'" + std::string(part) + "': expected SPLIT=SHARE, e.g. train=0.8"};
    }
    auto split = split_of(part.substr(0, eq));
    if (!split) return split.error();
    double share = 0;
    const std::string_view num = part.substr(eq + 1);
    const auto [end, ec] = std::from_chars(num.data(), num.data() + num.size(), share);
    if (ec != std::errc() || end != num.data() + num.size() || !(share > 0 && share <= 1)) {
      return Error{"'" + std::string(part) + "': expected a share in (0, 1]"};
    }
    for (const auto& [s, v] : rule.parts) {
      if (s == *split) return Error{"'" + std::string(part) + "': split given twice"};
    }
    rule.parts.emplace_back(*split, share);
    sum += share;
  }
  if (std::abs(sum - 1.0) > 1e-6) {
    return Error{"'" + std::string(text) + "': the shares sum to " + std::to_string(sum) +
                 ", expected 1"};
  }
  return rule;
}

}  // namespace

const char* split_name(Split s) {
  switch (s) {
    case Split::kTrain:
      return "train";
    case Split::kVal:
      return "val";
    case Split::kTest:
      return "test";
  }
  return "test";
}

bool is_scenario(std::string_view name) {
  return name == "day" || name == "night-lit" || name == "night-dark";
}

Result<SplitPlan> SplitPlan::parse(std::string_view spec) {
  SplitPlan plan;
  if (spec.empty()) return plan;
  for (std::string_view text : split_on(spec, ';')) {
    auto rule = parse_rule(text);
    if (!rule) return Error{"split " + rule.error().message};
    for (const Rule& r : plan.rules_) {
      if (r.scenario == rule->scenario) {
        return Error{"split '" + r.scenario + "': scenario given twice"};
      }
    }
    plan.rules_.push_back(std::move(*rule));
  }
  return plan;
}

std::vector<Split> SplitPlan::assign(std::string_view scenario, std::size_t frames) const {
  std::vector<Split> out(frames, Split::kTest);
  for (const Rule& r : rules_) {
    if (r.scenario != scenario) continue;
    double cum = 0;
    std::size_t begin = 0;
    for (std::size_t k = 0; k < r.parts.size(); ++k) {
      cum += r.parts[k].second;
      const std::size_t end =
          k + 1 == r.parts.size()
              ? frames
              : std::min(frames, std::size_t(std::llround(cum * double(frames))));
      for (std::size_t i = begin; i < end; ++i) out[i] = r.parts[k].first;
      begin = std::max(begin, end);
    }
  }
  return out;
}

}  // namespace evfuse::dataset
