#include "evfuse/eval/format.hpp"

#include <cstdio>
#include <functional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace evfuse::eval {

namespace {

using Json = nlohmann::ordered_json;

Json opt(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

Json class_json(const ClassResult& c, Metric m) {
  Json j = {{"ap", opt(c.ap)}};
  if (m == Metric::kCoco) {
    j["ap50"] = opt(c.ap50);
    j["ap75"] = opt(c.ap75);
  }
  j["precision"] = c.precision;
  j["recall"] = opt(c.recall);
  j["gt"] = c.gt;
  j["det"] = c.det;
  j["tp"] = c.tp;
  j["fp"] = c.fp;
  j["fn"] = c.fn;
  return j;
}

Json table_json(const Table& t, Metric m) {
  Json classes = Json::object();
  for (const auto& [name, c] : t.classes) classes[name] = class_json(c, m);
  Json j = {{"classes", classes}, {"map", opt(t.map)}};
  if (m == Metric::kCoco) {
    j["map50"] = opt(t.map50);
    j["map75"] = opt(t.map75);
  }
  j["classes_without_gt"] = t.classes_without_gt;
  return j;
}

Json report_json(const Report& r, bool header) {
  Json j = Json::object();
  if (header) {
    j["metric"] = r.metric == Metric::kVoc ? "voc" : "coco";
    j["iou"] = r.iou;
    j["conf"] = r.conf;
  }
  const Json all = table_json(r.all, r.metric);
  for (const auto& [k, v] : all.items()) j[k] = v;
  j["gt_frames"] = r.gt_frames;
  j["gt_frames_without_pred"] = r.gt_frames_without_pred;
  j["pred_frames_without_gt"] = r.pred_frames_without_gt;
  Json groups = Json::object();
  for (const auto& [key, values] : r.groups) {
    Json g = Json::object();
    for (const auto& [v, t] : values) g[v] = table_json(t, r.metric);
    groups[key] = g;
  }
  j["groups"] = groups;
  return j;
}

std::string pct(const std::optional<double>& v) {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", *v * 100.0);
  return buf;
}

/// The table of one section for every method: `pick` selects the section's Table (or null).
void section(std::ostringstream& out, const std::string& title,
             const std::vector<NamedReport>& reports,
             const std::function<const Table*(const Report&)>& pick) {
  std::set<std::string> classes;
  for (const auto& [name, r] : reports) {
    if (const Table* t = pick(r)) {
      for (const auto& [c, res] : t->classes) classes.insert(c);
    }
  }
  out << "\n**" << title << "**\n\n| Class |";
  for (const auto& [name, r] : reports)
    out << " " << name << " AP | " << name << " P | " << name << " R |";
  out << "\n|---|";
  for (std::size_t i = 0; i < reports.size(); ++i) out << "---:|---:|---:|";
  out << "\n";
  for (const auto& c : classes) {
    out << "| " << c << " |";
    for (const auto& [name, r] : reports) {
      const Table* t = pick(r);
      const auto it = t != nullptr ? t->classes.find(c) : decltype(t->classes.end()){};
      if (t == nullptr || it == t->classes.end()) {
        out << " - | - | - |";
        continue;
      }
      out << " " << pct(it->second.ap) << " | " << pct(it->second.precision) << " | "
          << pct(it->second.recall) << " |";
    }
    out << "\n";
  }
  out << "| **mAP** |";
  for (const auto& [name, r] : reports) {
    const Table* t = pick(r);
    out << " **" << pct(t != nullptr ? t->map : std::nullopt) << "** | | |";
  }
  out << "\n";
}

}  // namespace

std::string to_json(const std::vector<NamedReport>& reports) {
  if (reports.size() == 1) return report_json(reports.front().second, true).dump(2) + "\n";
  Json j = Json::object();
  if (!reports.empty()) {
    const Report& r = reports.front().second;
    j["metric"] = r.metric == Metric::kVoc ? "voc" : "coco";
    j["iou"] = r.iou;
    j["conf"] = r.conf;
  }
  Json methods = Json::object();
  for (const auto& [name, r] : reports) methods[name] = report_json(r, false);
  j["methods"] = methods;
  return j.dump(2) + "\n";
}

std::string to_markdown(const std::vector<NamedReport>& reports) {
  std::ostringstream out;
  if (reports.empty()) return "";
  const Report& first = reports.front().second;
  char head[160];
  std::snprintf(
      head, sizeof head, "AP (%s, IoU %s), precision and recall at confidence %.2f, in %%",
      first.metric == Metric::kVoc ? "VOC all-point" : "COCO 101-point",
      first.metric == Metric::kVoc ? std::to_string(first.iou).substr(0, 4).c_str() : "0.50:0.95",
      first.conf);
  out << head << "\n";
  section(out, "All frames", reports, [](const Report& r) { return &r.all; });
  std::set<std::pair<std::string, std::string>> groups;
  for (const auto& [name, r] : reports) {
    for (const auto& [k, values] : r.groups) {
      for (const auto& [v, t] : values) groups.insert({k, v});
    }
  }
  for (const auto& [k, v] : groups) {
    section(out, k + " = " + v, reports, [k = k, v = v](const Report& r) -> const Table* {
      const auto g = r.groups.find(k);
      if (g == r.groups.end()) return nullptr;
      const auto t = g->second.find(v);
      return t == g->second.end() ? nullptr : &t->second;
    });
  }
  return out.str();
}

}  // namespace evfuse::eval
