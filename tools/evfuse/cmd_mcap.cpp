// evfuse mcap info | export | recover: what is in a recording, one topic out to files, and a
// cut-off recording rewritten whole (common/io's MCAP reader and writer, services/playback).
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "evfuse/io/mcap.hpp"
#include "playback/export.hpp"

namespace evfuse::cli {

namespace {

using json = nlohmann::ordered_json;
namespace mcap = io::mcap;

std::int64_t ns(const std::optional<Timestamp>& t) { return t ? t->time_since_epoch().count() : 0; }

json info_json(const std::string& file, const mcap::FileInfo& i) {
  json channels = json::object();
  for (const auto& [id, c] : i.channels) {
    const auto s = i.schemas.find(c.channel.schema_id);
    channels[c.channel.topic] = {
        {"id", id},
        {"schema", s == i.schemas.end() ? "" : s->second.name},
        {"schema_encoding", s == i.schemas.end() ? "" : s->second.encoding},
        {"message_encoding", c.channel.message_encoding},
        {"messages", c.messages},
        {"first_log_time_ns", ns(c.first_log_time)},
        {"last_log_time_ns", ns(c.last_log_time)}};
  }
  json compressions = json::array();
  for (const auto& c : i.compressions) compressions.push_back(c.empty() ? "none" : c);
  const double span =
      i.start && i.end ? std::chrono::duration<double>(*i.end - *i.start).count() : 0;
  return {{"file", file},
          {"library", i.library},
          {"profile", i.profile},
          {"messages", i.messages},
          {"chunks", i.chunks},
          {"schemas", i.schemas.size()},
          {"start_ns", ns(i.start)},
          {"end_ns", ns(i.end)},
          {"duration_s", span},
          {"compression", compressions},
          {"compressed_bytes", i.compressed_bytes},
          {"uncompressed_bytes", i.uncompressed_bytes},
          {"file_bytes", i.file_bytes},
          {"has_summary", i.has_summary},
          {"truncated", i.truncated},
          {"skipped_bytes", i.skipped_bytes},
          {"channels", channels}};
}

void print_info(const json& j) {
  std::cout << j["file"].get<std::string>() << ": " << j["messages"] << " messages in "
            << j["chunks"] << " chunks, " << j["duration_s"].get<double>() << " s, "
            << j["file_bytes"] << " bytes (compression " << j["compression"].dump() << ")"
            << (j["truncated"].get<bool>() ? ", TRUNCATED (evfuse mcap recover)" : "") << "\n";
  for (const auto& [topic, c] : j["channels"].items()) {
    std::cout << "  " << topic << "  " << c["schema"].get<std::string>() << "  " << c["messages"]
              << " messages\n";
  }
}

void add_info(CLI::App& mcap_cmd, int& exit_code) {
  auto file = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  CLI::App* cmd = mcap_cmd.add_subcommand(
      "info", "Channels, schemas, message counts, time range and compression of an MCAP file");
  cmd->add_option("file", *file, "MCAP file")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", *as_json, "print JSON");
  cmd->callback([file, as_json, &exit_code] {
    auto r = mcap::Reader::open(*file);
    if (!r) {
      std::cerr << "evfuse mcap info: " << r.error().message << std::endl;
      exit_code = 2;
      return;
    }
    const json j = info_json(*file, r->info());
    if (*as_json) {
      std::cout << j.dump(2) << std::endl;
    } else {
      print_info(j);
    }
    exit_code = 0;
  });
}

void add_export(CLI::App& mcap_cmd, int& exit_code) {
  auto o = std::make_shared<playback::ExportOptions>();
  auto file = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto classes = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  CLI::App* cmd = mcap_cmd.add_subcommand(
      "export",
      "One topic to files: images -> PNG + timestamps.csv, events -> EVT 3.0 events.raw, "
      "detections / objects -> OpenLABEL objects.json, others -> messages.jsonl");
  cmd->add_option("file", *file, "MCAP file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--topic", o->topic, "recorded topic")->required();
  cmd->add_option("-o,--out", *out, "output folder (created)")->required();
  cmd->add_option("--classes", *classes, "class-map YAML (default: the TUMTraf classes)");
  cmd->add_option("--sensor-clock", o->sensor_clock,
                  "images: t_us of timestamps.csv on the sensor clock of this event-packet topic "
                  "(as its events.raw; for evfuse label / frames / calibrate)");
  cmd->add_flag("--json", *as_json, "print a JSON report");
  cmd->callback([o, file, out, classes, as_json, &exit_code] {
    o->file = *file;
    o->out_dir = *out;
    o->class_map = *classes;
    auto r = playback::export_topic(*o);
    if (!r) {
      std::cerr << "evfuse mcap export: " << r.error().message << std::endl;
      exit_code = 2;
      return;
    }
    json files = json::array();
    for (const auto& f : r->files) files.push_back(f.string());
    const json j = {{"topic", r->topic},       {"type", r->type},     {"format", r->format},
                    {"messages", r->messages}, {"errors", r->errors}, {"events", r->events},
                    {"unmapped", r->unmapped}, {"files", files}};
    if (*as_json) {
      std::cout << j.dump(2) << std::endl;
    } else {
      std::cout << r->topic << ": " << r->messages << " messages -> " << files.dump() << " ("
                << r->format << ", " << r->errors << " not decodable)\n";
    }
    exit_code = r->errors > 0 ? 1 : 0;
  });
}

void add_recover(CLI::App& mcap_cmd, int& exit_code) {
  auto in = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  CLI::App* cmd = mcap_cmd.add_subcommand(
      "recover", "Rewrite a cut-off recording (SIGKILL, power loss) into a complete, indexed file");
  cmd->add_option("in", *in, "MCAP file, possibly truncated")->required()->check(CLI::ExistingFile);
  cmd->add_option("out", *out, "MCAP file to write")->required();
  cmd->add_flag("--json", *as_json, "print JSON");
  cmd->callback([in, out, as_json, &exit_code] {
    if (std::filesystem::weakly_canonical(*in) == std::filesystem::weakly_canonical(*out)) {
      std::cerr << "evfuse mcap recover: the output must differ from the input" << std::endl;
      exit_code = 2;
      return;
    }
    auto r = mcap::recover(*in, *out, mcap::WriterOptions{});
    if (!r) {
      std::cerr << "evfuse mcap recover: " << r.error().message << std::endl;
      exit_code = 2;
      return;
    }
    const json j = {{"messages", r->messages},
                    {"chunks", r->chunks},
                    {"input_truncated", r->input_truncated},
                    {"skipped_bytes", r->skipped_bytes}};
    if (*as_json) {
      std::cout << j.dump(2) << std::endl;
    } else {
      std::cout << *out << ": " << r->messages << " messages recovered"
                << (r->input_truncated ? " (input was truncated, " : " (input was complete, ")
                << r->skipped_bytes << " bytes skipped)\n";
    }
    exit_code = 0;
  });
}

}  // namespace

void add_mcap(CLI::App& app, int& exit_code) {
  CLI::App* cmd = app.add_subcommand("mcap", "Inspect, export and recover MCAP recordings");
  cmd->require_subcommand(1);
  add_info(*cmd, exit_code);
  add_export(*cmd, exit_code);
  add_recover(*cmd, exit_code);
}

}  // namespace evfuse::cli
