#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "evfuse/io/format.hpp"
#include "evfuse/io/reader.hpp"

namespace evfuse::cli {

namespace {

nlohmann::json to_json(const io::InspectSummary& s) {
  return {{"format", std::string(io::to_string(s.format))},
          {"width", s.width},
          {"height", s.height},
          {"events", s.events},
          {"off", s.off},
          {"on", s.on},
          {"t_min_us", s.t_min_us},
          {"t_max_us", s.t_max_us},
          {"sum_t_us", s.sum_t_us},
          {"sum_x", s.sum_x},
          {"sum_y", s.sum_y},
          {"triggers", s.triggers},
          {"errors", s.errors}};
}

void print_text(const std::string& file, const io::InspectSummary& s) {
  std::cout << file << ": " << io::to_string(s.format) << ", " << s.width << "x" << s.height
            << "\n  CD events " << s.events << " (OFF " << s.off << ", ON " << s.on << ")"
            << "\n  t " << s.t_min_us << " .. " << s.t_max_us << " us ("
            << static_cast<double>(s.t_max_us - s.t_min_us) / 1e6 << " s)"
            << "\n  triggers " << s.triggers << ", corrupt words skipped " << s.errors << "\n";
}

}  // namespace

void add_inspect(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("inspect", "Decode an event file and print its summary figures");
  auto file = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  cmd->add_option("FILE", *file, "RAW (EVT 2.0/2.1/3.0), DAT or text event file")->required();
  cmd->add_option("--format", *format, "override detection: evt2|evt21|evt3|dat|csv");
  cmd->add_flag("--json", *as_json, "print JSON");
  cmd->callback([file, format, as_json, &exit_code] {
    std::optional<io::Format> f;
    if (!format->empty()) {
      f = io::parse_format(*format);
      if (!f) {
        std::cerr << "evfuse inspect: --format '" << *format
                  << "': expected evt2, evt21, evt3, dat or csv\n";
        exit_code = 2;
        return;
      }
    }
    auto summary = io::inspect(*file, f);
    if (!summary) {
      std::cerr << "evfuse inspect: " << summary.error().message << "\n";
      exit_code = 1;
      return;
    }
    if (*as_json) {
      std::cout << to_json(summary.value()).dump() << std::endl;
    } else {
      print_text(*file, summary.value());
    }
  });
}

}  // namespace evfuse::cli
