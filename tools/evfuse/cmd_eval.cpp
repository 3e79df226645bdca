// evfuse eval: AP / precision / recall of OpenLABEL predictions against OpenLABEL ground truth,
// per class and per group, as text, JSON, Markdown and PR / ablation plots.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "evfuse/eval/evaluator.hpp"
#include "evfuse/eval/format.hpp"
#include "evfuse/eval/perturb.hpp"
#include "evfuse/io/openlabel.hpp"
#include "evfuse/vision/plot.hpp"

namespace evfuse::cli {

namespace {

struct EvalArgs {
  std::string gt;
  std::vector<std::string> preds;
  std::string metric = "voc";
  double iou = 0.5, conf = 0.3, min_height = 0;
  std::vector<std::string> by, ignore;
  std::int64_t match_time_us = -1;
  bool json = false, markdown = false;
  std::string plots;
};

/// Reads a label file leniently; warnings for skipped objects go to stderr.
Result<eval::Dataset> load(const std::string& path) {
  auto labels = io::read_openlabel(path, io::ReadOptions{true});
  if (!labels) return labels.error();
  if (!labels->skipped.empty()) {
    std::cerr << "evfuse eval: " << path << ": skipped " << labels->skipped.size()
              << " object(s), first: " << labels->skipped.front() << "\n";
  }
  return eval::from_labels(*labels);
}

Result<eval::Box> parse_region(const std::string& text) {
  eval::Box b;
  char c1 = 0, c2 = 0, c3 = 0;
  std::istringstream in(text);
  if (!(in >> b.x0 >> c1 >> b.y0 >> c2 >> b.x1 >> c3 >> b.y1) || c1 != ',' || c2 != ',' ||
      c3 != ',' || !in.eof() || b.x1 < b.x0 || b.y1 < b.y0) {
    return Error{"--ignore '" + text + "': expected x0,y0,x1,y1 in px with x1 >= x0, y1 >= y0"};
  }
  return b;
}

Result<eval::Params> to_params(const EvalArgs& a) {
  eval::Params p;
  p.metric = a.metric == "coco" ? eval::Metric::kCoco : eval::Metric::kVoc;
  p.iou = a.iou;
  p.conf = a.conf;
  p.by = a.by;
  p.min_height = a.min_height;
  for (const auto& r : a.ignore) {
    auto b = parse_region(r);
    if (!b) return b.error();
    p.ignore_regions.push_back(*b);
  }
  if (a.match_time_us >= 0) p.match_time = Microseconds{a.match_time_us};
  if (Status s = p.validate(); !s) return Error{"--" + s.error().message};
  return p;
}

/// "NAME=FILE" or "FILE" (named after its stem).
std::pair<std::string, std::string> split_pred(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq != std::string::npos && eq > 0) return {arg.substr(0, eq), arg.substr(eq + 1)};
  return {std::filesystem::path(arg).stem().string(), arg};
}

std::string file_safe(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

Status write_png(const std::filesystem::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image)) return Error{"cannot write " + path.string()};
  return {};
}

/// PR curve per class (every method on one plot) and the confidence ablation per method.
Status write_plots(const std::filesystem::path& dir, const std::vector<eval::NamedReport>& reps) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{"--plots " + dir.string() + ": " + ec.message()};
  std::set<std::string> classes;
  for (const auto& [name, r] : reps) {
    for (const auto& [c, res] : r.all.classes) {
      if (res.ap) classes.insert(c);
    }
  }
  for (const auto& cls : classes) {
    vision::PlotParams pp;
    pp.title = "Precision-recall: " + cls;
    pp.x_label = "recall";
    pp.y_label = "precision";
    std::vector<vision::PlotSeries> series;
    for (const auto& [name, r] : reps) {
      const auto it = r.all.classes.find(cls);
      if (it == r.all.classes.end() || !it->second.ap) continue;
      char label[96];
      std::snprintf(label, sizeof label, "%s (AP %.1f)", name.c_str(), *it->second.ap * 100);
      vision::PlotSeries s{label, {}, false, false};
      for (const auto& pt : it->second.curve) s.points.emplace_back(pt.recall, pt.precision);
      series.push_back(std::move(s));
    }
    if (Status s =
            write_png(dir / ("pr_" + file_safe(cls) + ".png"), vision::line_plot(pp, series));
        !s) {
      return s;
    }
  }
  for (const auto& [name, r] : reps) {
    vision::PlotParams pp;
    pp.title = "AP over the confidence threshold: " + name;
    pp.x_label = "confidence threshold";
    pp.y_label = "AP";
    pp.x_min = 0.3;
    pp.x_max = 0.9;
    pp.x_ticks = 6;
    std::vector<vision::PlotSeries> series;
    for (const auto& [cls, res] : r.all.classes) {
      if (!res.ap) continue;
      vision::PlotSeries s{cls, {}, false, true};
      for (const auto& [thr, ap] : res.ablation) s.points.emplace_back(thr, ap);
      series.push_back(std::move(s));
    }
    if (Status s = write_png(dir / ("ablation_" + file_safe(name) + ".png"),
                             vision::line_plot(pp, series));
        !s) {
      return s;
    }
  }
  return {};
}

int run_eval(const EvalArgs& a) {
  auto params = to_params(a);
  if (!params) {
    std::cerr << "evfuse eval: " << params.error().message << "\n";
    return 2;
  }
  auto gt = load(a.gt);
  if (!gt) {
    std::cerr << "evfuse eval: " << gt.error().message << "\n";
    return 2;
  }
  std::vector<eval::NamedReport> reports;
  const eval::Evaluator evaluator(*params);
  for (const auto& arg : a.preds) {
    const auto [name, file] = split_pred(arg);
    auto pred = load(file);
    if (!pred) {
      std::cerr << "evfuse eval: " << pred.error().message << "\n";
      return 2;
    }
    auto rep = evaluator.process(*gt, *pred);
    if (!rep) {
      std::cerr << "evfuse eval: " << file << ": " << rep.error().message << "\n";
      return 2;
    }
    if (rep->pred_frames_without_gt > 0) {
      std::cerr << "evfuse eval: " << file << ": " << rep->pred_frames_without_gt
                << " frame(s) without ground truth skipped\n";
    }
    reports.emplace_back(name, std::move(rep.value()));
  }
  if (!a.plots.empty()) {
    if (Status s = write_plots(a.plots, reports); !s) {
      std::cerr << "evfuse eval: " << s.error().message << "\n";
      return 1;
    }
  }
  if (a.json) std::cout << eval::to_json(reports);
  if (a.markdown || !a.json) std::cout << eval::to_markdown(reports);
  std::cout.flush();
  return std::cout ? 0 : 1;
}

/// A reproducible data set of about `boxes` ground-truth boxes and as many detections.
std::pair<eval::Dataset, eval::Dataset> synthetic(std::size_t boxes, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0, 1800), size(10, 200), jitter(-8, 8), score(0, 1);
  const char* classes[] = {"CAR", "TRUCK", "BUS", "VAN", "PEDESTRIAN", "BICYCLE", "MOTORCYCLE"};
  eval::Dataset gt, pred;
  const std::size_t per_frame = 50;
  for (std::size_t f = 0; f * per_frame < boxes; ++f) {
    eval::Frame g{static_cast<std::int64_t>(f),
                  Microseconds{static_cast<std::int64_t>(f) * 20000},
                  true,
                  {},
                  {}};
    eval::Frame p = g;
    for (std::size_t i = 0; i < per_frame; ++i) {
      const double x = pos(rng), y = pos(rng) * 0.6, w = size(rng), h = size(rng);
      const std::string cls = classes[rng() % 7];
      g.objects.push_back({cls, {x, y, x + w, y + h}, 1.0, {}});
      const double dx = jitter(rng), dy = jitter(rng);
      p.objects.push_back({cls, {x + dx, y + dy, x + dx + w, y + dy + h}, score(rng), {}});
    }
    gt.frames.push_back(std::move(g));
    pred.frames.push_back(std::move(p));
  }
  return {gt, pred};
}

int run_bench(std::size_t boxes) {
  const auto [gt, pred] = synthetic(boxes, 7);
  nlohmann::json out = {{"bench", "eval"}, {"gt_boxes", boxes}, {"pred_boxes", boxes}};
  for (auto m : {eval::Metric::kVoc, eval::Metric::kCoco}) {
    eval::Params p;
    p.metric = m;
    const auto t0 = std::chrono::steady_clock::now();
    auto rep = eval::Evaluator(p).process(gt, pred);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!rep) {
      std::cerr << "evfuse bench eval: " << rep.error().message << "\n";
      return 1;
    }
    const std::string key = m == eval::Metric::kVoc ? "voc" : "coco";
    out[key + "_s"] = s;
    out[key + "_map"] = rep->all.map.value_or(0);
  }
  out["coco_over_voc"] = out["coco_s"].get<double>() / out["voc_s"].get<double>();
  std::cout << out.dump() << std::endl;
  return 0;
}

}  // namespace

void add_eval(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand(
      "eval", "AP, precision and recall of OpenLABEL detections against OpenLABEL ground truth");
  cmd->add_option("--gt", a->gt, "ground-truth OpenLABEL file (e.g. labels_rgb.json)")->required();
  cmd->add_option("--pred", a->preds,
                  "predictions, FILE or NAME=FILE (repeat to compare methods; scores from the "
                  "num attribute 'score' or 'confidence')")
      ->required();
  cmd->add_option("--metric", a->metric,
                  "voc (all-point AP at --iou) | coco (101-point, IoU "
                  "0.50:0.05:0.95)")
      ->check(CLI::IsMember({"voc", "coco"}))
      ->capture_default_str();
  cmd->add_option("--iou", a->iou, "IoU threshold of a match (voc AP, precision, recall)")
      ->check(CLI::Range(1e-9, 1.0))
      ->capture_default_str();
  cmd->add_option("--conf", a->conf, "confidence threshold of precision and recall")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--by", a->by,
                  "group by a frame property (scenario, flow) or an object attribute (moving, "
                  "occlusion, source); repeatable; missing values group as 'unknown'");
  cmd->add_option("--min-height", a->min_height, "px; lower boxes are ignored (not TP, FP, FN)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--ignore", a->ignore, "x0,y0,x1,y1 px: boxes centred inside are ignored");
  cmd->add_option("--match-time-us", a->match_time_us,
                  "pair frames by timestamp within this many us instead of by frame id")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{3'600'000'000}));
  cmd->add_flag("--json", a->json, "print the JSON report");
  cmd->add_flag("--markdown", a->markdown, "print the Markdown tables (the default output)");
  cmd->add_option("--plots", a->plots, "write pr_<CLASS>.png and ablation_<NAME>.png here");
  cmd->callback([a, &exit_code] { exit_code = run_eval(*a); });
}

void add_perturb_labels(CLI::App& app, int& exit_code) {
  struct Args {
    std::string in, out;
    eval::PerturbParams p;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "perturb-labels",
      "Simulated detections from ground truth (misses, jitter, false positives, scores), "
      "written as an OpenLABEL prediction file for evfuse eval");
  cmd->add_option("--in", a->in, "ground-truth OpenLABEL file")->required();
  cmd->add_option("--out", a->out, "prediction OpenLABEL file to write")->required();
  cmd->add_option("--miss-rate", a->p.miss_rate, "fraction of boxes not detected")
      ->capture_default_str();
  cmd->add_option("--jitter", a->p.jitter, "std dev of centre/size noise, fraction of box size")
      ->capture_default_str();
  cmd->add_option("--false-positives", a->p.false_positives, "mean false positives per frame")
      ->capture_default_str();
  cmd->add_option("--seed", a->p.seed, "random seed; same seed = same file")->capture_default_str();
  cmd->callback([a, &exit_code] {
    if (Status s = a->p.validate(); !s) {
      std::cerr << "evfuse perturb-labels: --" << s.error().message << "\n";
      exit_code = 2;
      return;
    }
    auto gt = io::read_openlabel(a->in, io::ReadOptions{true});
    if (!gt) {
      std::cerr << "evfuse perturb-labels: " << gt.error().message << "\n";
      exit_code = 2;
      return;
    }
    if (Status s = io::write_openlabel(a->out, eval::Perturber(a->p).process(*gt)); !s) {
      std::cerr << "evfuse perturb-labels: " << s.error().message << "\n";
      exit_code = 1;
    }
  });
}

void add_bench_eval(CLI::App& bench, int& exit_code) {
  auto boxes = std::make_shared<std::size_t>(100000);
  auto* cmd = bench.add_subcommand("eval", "Seconds to evaluate N boxes (voc and coco), as JSON");
  cmd->add_option("--boxes", *boxes, "ground-truth boxes (and as many detections)")
      ->check(CLI::Range(std::size_t{50}, std::size_t{10'000'000}))
      ->capture_default_str();
  cmd->callback([boxes, &exit_code] { exit_code = run_bench(*boxes); });
}

}  // namespace evfuse::cli
