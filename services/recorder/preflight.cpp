// Params::preflight(): compiled into the service only (it needs the DDS profile checks).
#include "evfuse/dds/participant.hpp"
#include "evfuse/wire/cdr.hpp"
#include "recorder/params.hpp"

namespace evfuse::recorder {

config::Issues Params::preflight() const {
  config::Issues issues;
  dds::ProfileNeeds needs;
  for (const std::string& t : topics) {
    auto spec = wire::parse_topic_spec(t);
    if (!spec) {
      issues.push_back({"input.topics", spec.error().message});
      continue;
    }
    needs.readers.emplace_back(wire::msg_type_info(spec->type).reader_profile);
  }
  if (Status s = dds::check_endpoint_profiles(dds.profiles_file, needs); !s) {
    issues.push_back({"dds.profiles_file", s.error().message});
  }
  return issues;
}

}  // namespace evfuse::recorder
