#pragma once
/// @file
/// @brief Dataset splits by scenario, as the paper's "train during the day, detect at night":
/// a plan such as "day:train=0.8,val=0.2" cuts a day recording into contiguous blocks (first 80 %
/// of its frames train, the rest val; contiguous so that near-identical neighbouring frames do
/// not land on both sides); a scenario the plan does not name goes to test.

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "evfuse/core/result.hpp"

namespace evfuse::dataset {

/// @brief The three splits.
enum class Split { kTrain, kVal, kTest };

/// @brief "train", "val", "test".
const char* split_name(Split s);

/// @brief Scenario names evfuse knows: day, night-lit, night-dark.
bool is_scenario(std::string_view name);

/// @brief Which scenario goes to which splits, in which shares.
class SplitPlan {
 public:
  /// @brief One scenario's blocks, in order, with their shares (summing to 1).
  struct Rule {
    std::string scenario;
    std::vector<std::pair<Split, double>> parts;
  };

  /// @brief Parses "SCENARIO:SPLIT=SHARE,...[;SCENARIO:...]" (shares > 0 summing to 1 within
  /// 1e-6, each split once, each scenario once, scenarios of is_scenario()). Errors quote the
  /// part that is wrong and say what was expected.
  static Result<SplitPlan> parse(std::string_view spec);

  /// @brief The split of each of `frames` frames of a recording of `scenario`, in order.
  std::vector<Split> assign(std::string_view scenario, std::size_t frames) const;

  const std::vector<Rule>& rules() const { return rules_; }

 private:
  std::vector<Rule> rules_;
};

}  // namespace evfuse::dataset
