#include "evfuse/eval/evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <unordered_map>

namespace evfuse::eval {

namespace {

/// A GT frame and the prediction frame paired with it (null: none).
struct FramePair {
  const Frame* gt = nullptr;
  const Frame* pred = nullptr;
  std::size_t pred_order = 0;  ///< position of `pred` in the prediction file
};

/// Which frames and objects one table covers.
struct Scope {
  std::function<bool(const Frame&)> frame_in = [](const Frame&) { return true; };
  std::function<bool(const Object&)> gt_in = [](const Object&) { return true; };
  std::function<bool(const Object&)> det_in = [](const Object&) { return true; };
};

/// One counted detection in the ranking.
struct Ranked {
  double score;
  std::size_t frame_order, object;
  bool tp;
};

/// All counted detections of one class at one IoU threshold, and the counted ground truth.
struct Ranking {
  std::vector<Ranked> dets;
  std::size_t n_gt = 0;
};

bool ignored_by_params(const Object& o, const Params& p) {
  if (o.box.height() < p.min_height) return true;
  const double cx = (o.box.x0 + o.box.x1) / 2, cy = (o.box.y0 + o.box.y1) / 2;
  return std::any_of(p.ignore_regions.begin(), p.ignore_regions.end(), [&](const Box& r) {
    return cx >= r.x0 && cx <= r.x1 && cy >= r.y0 && cy <= r.y1;
  });
}

/// Index of the best still-free GT among `candidates` with IoU >= t (first on ties), or -1.
long best_match(const Object& det, const Frame& gt, const std::vector<std::size_t>& candidates,
                const std::vector<bool>& eligible, const std::vector<bool>& taken, double t) {
  long best = -1;
  double best_iou = -1;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (!eligible[k] || taken[k]) continue;
    const double v = iou(det.box, gt.objects[candidates[k]].box);
    if (v >= t && v > best_iou) {
      best = static_cast<long>(k);
      best_iou = v;
    }
  }
  return best;
}

void match_frame(const FramePair& fp, const std::string& cls, double t, const Scope& s,
                 const Params& p, Ranking& out) {
  const Frame& g = *fp.gt;
  std::vector<std::size_t> gts;
  std::vector<bool> counted, ignored;
  for (std::size_t i = 0; i < g.objects.size(); ++i) {
    if (g.objects[i].cls != cls) continue;
    const bool c = s.gt_in(g.objects[i]) && !ignored_by_params(g.objects[i], p);
    gts.push_back(i);
    counted.push_back(c);
    ignored.push_back(!c);
    if (c) ++out.n_gt;
  }
  if (fp.pred == nullptr) return;
  std::vector<std::size_t> dets;
  for (std::size_t i = 0; i < fp.pred->objects.size(); ++i) {
    if (fp.pred->objects[i].cls == cls) dets.push_back(i);
  }
  std::stable_sort(dets.begin(), dets.end(), [&](std::size_t a, std::size_t b) {
    return fp.pred->objects[a].score > fp.pred->objects[b].score;
  });
  std::vector<bool> taken(gts.size(), false);
  const std::vector<bool> never(gts.size(), false);
  for (std::size_t d : dets) {
    const Object& det = fp.pred->objects[d];
    const long m = best_match(det, g, gts, counted, taken, t);
    if (m >= 0) {
      taken[static_cast<std::size_t>(m)] = true;
      out.dets.push_back({det.score, fp.pred_order, d, true});
    } else if (best_match(det, g, gts, ignored, never, t) < 0 && s.det_in(det) &&
               !ignored_by_params(det, p)) {
      out.dets.push_back({det.score, fp.pred_order, d, false});
    }
  }
}

Ranking rank(const std::vector<FramePair>& pairs, const std::string& cls, double t, const Scope& s,
             const Params& p) {
  Ranking r;
  for (const auto& fp : pairs) {
    if (s.frame_in(*fp.gt)) match_frame(fp, cls, t, s, p, r);
  }
  std::stable_sort(r.dets.begin(), r.dets.end(), [](const Ranked& a, const Ranked& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.frame_order != b.frame_order) return a.frame_order < b.frame_order;
    return a.object < b.object;
  });
  return r;
}

/// Recall and precision after each of the first `n` ranked detections.
void curves(const Ranking& r, std::size_t n, std::vector<double>& recall,
            std::vector<double>& precision) {
  recall.clear();
  precision.clear();
  std::size_t tp = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (r.dets[i].tp) ++tp;
    recall.push_back(static_cast<double>(tp) / static_cast<double>(r.n_gt));
    precision.push_back(static_cast<double>(tp) / static_cast<double>(i + 1));
  }
}

/// Detections with score >= `thr` (the ranking is sorted by descending score).
std::size_t count_at_least(const Ranking& r, double thr) {
  return static_cast<std::size_t>(
      std::find_if(r.dets.begin(), r.dets.end(), [&](const Ranked& d) { return d.score < thr; }) -
      r.dets.begin());
}

double ap_of(const Ranking& r, std::size_t n, Metric m) {
  std::vector<double> rec, prec;
  curves(r, n, rec, prec);
  return m == Metric::kVoc ? voc_ap(rec, prec) : coco_ap(rec, prec);
}

std::vector<double> coco_thresholds() {
  std::vector<double> t;
  for (int k = 0; k < 10; ++k) t.push_back((50.0 + 5.0 * k) / 100.0);
  return t;
}

ClassResult evaluate_class(const std::vector<FramePair>& pairs, const std::string& cls,
                           const Scope& s, const Params& p, std::size_t& ranked) {
  ClassResult c;
  const Ranking main = rank(pairs, cls, p.iou, s, p);
  ranked = main.dets.size();
  c.gt = main.n_gt;
  c.det = count_at_least(main, p.conf);
  c.tp = static_cast<std::size_t>(std::count_if(main.dets.begin(),
                                                main.dets.begin() + static_cast<long>(c.det),
                                                [](const Ranked& d) { return d.tp; }));
  c.fp = c.det - c.tp;
  c.fn = c.gt - c.tp;
  c.precision = c.det > 0 ? static_cast<double>(c.tp) / static_cast<double>(c.det) : 0.0;
  if (c.gt == 0) return c;
  c.recall = static_cast<double>(c.tp) / static_cast<double>(c.gt);
  std::vector<double> rec, prec;
  curves(main, main.dets.size(), rec, prec);
  for (std::size_t i = 0; i < rec.size(); ++i)
    c.curve.push_back({rec[i], prec[i], main.dets[i].score});
  if (p.metric == Metric::kVoc) {
    c.ap = voc_ap(rec, prec);
    for (double thr : p.ablation_thresholds) {
      c.ablation.emplace_back(thr, ap_of(main, count_at_least(main, thr), Metric::kVoc));
    }
    return c;
  }
  std::vector<Ranking> per_t;
  for (double t : coco_thresholds()) per_t.push_back(rank(pairs, cls, t, s, p));
  const auto mean_ap = [&](double thr) {
    double sum = 0;
    for (const auto& r : per_t) sum += ap_of(r, count_at_least(r, thr), Metric::kCoco);
    return sum / static_cast<double>(per_t.size());
  };
  c.ap = mean_ap(-INFINITY);
  c.ap50 = ap_of(per_t[0], per_t[0].dets.size(), Metric::kCoco);
  c.ap75 = ap_of(per_t[5], per_t[5].dets.size(), Metric::kCoco);
  for (double thr : p.ablation_thresholds) c.ablation.emplace_back(thr, mean_ap(thr));
  return c;
}

std::optional<double> mean_of(const Table& t, std::optional<double> ClassResult::*field) {
  double sum = 0;
  std::size_t n = 0;
  for (const auto& [name, c] : t.classes) {
    if (!(c.*field)) continue;
    sum += *(c.*field);
    ++n;
  }
  if (n == 0) return std::nullopt;
  return sum / static_cast<double>(n);
}

Table evaluate_table(const std::vector<FramePair>& pairs, const std::set<std::string>& classes,
                     const Scope& s, const Params& p) {
  Table t;
  for (const auto& cls : classes) {
    std::size_t ranked = 0;
    ClassResult c = evaluate_class(pairs, cls, s, p, ranked);
    if (c.gt == 0 && ranked == 0) continue;
    if (c.gt == 0) t.classes_without_gt.push_back(cls);
    t.classes.emplace(cls, std::move(c));
  }
  t.map = mean_of(t, &ClassResult::ap);
  if (p.metric == Metric::kCoco) {
    t.map50 = mean_of(t, &ClassResult::ap50);
    t.map75 = mean_of(t, &ClassResult::ap75);
  }
  return t;
}

Result<std::vector<FramePair>> pair_frames(const Dataset& gt, const Dataset& pred, const Params& p,
                                           std::size_t& pred_unused) {
  std::vector<FramePair> pairs;
  std::vector<bool> used(pred.frames.size(), false);
  if (!p.match_time) {
    std::unordered_map<std::int64_t, std::size_t> by_index;
    for (std::size_t i = 0; i < pred.frames.size(); ++i) by_index.emplace(pred.frames[i].index, i);
    for (const auto& g : gt.frames) {
      const auto it = by_index.find(g.index);
      FramePair fp{&g, nullptr, 0};
      if (it != by_index.end() && !used[it->second]) {
        fp.pred = &pred.frames[it->second];
        fp.pred_order = it->second;
        used[it->second] = true;
      }
      pairs.push_back(fp);
    }
  } else {
    for (const auto* d : {&gt, &pred}) {
      for (const auto& f : d->frames) {
        if (!f.timed) {
          return Error{std::string(d == &gt ? "ground truth" : "predictions") + " frame " +
                       std::to_string(f.index) + " has no timestamp (--match-time-us needs one)"};
        }
      }
    }
    for (const auto& g : gt.frames) {
      FramePair fp{&g, nullptr, 0};
      std::int64_t best = p.match_time->count() + 1;
      for (std::size_t i = 0; i < pred.frames.size(); ++i) {
        const std::int64_t d = std::llabs((pred.frames[i].t - g.t).count());
        if (!used[i] && d < best) {
          best = d;
          fp.pred = &pred.frames[i];
          fp.pred_order = i;
        }
      }
      if (fp.pred != nullptr) used[fp.pred_order] = true;
      pairs.push_back(fp);
    }
  }
  pred_unused = static_cast<std::size_t>(std::count(used.begin(), used.end(), false));
  return pairs;
}

std::string value_or_unknown(const std::map<std::string, std::string>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() || it->second.empty() ? "unknown" : it->second;
}

}  // namespace

Status Params::validate() const {
  if (!(iou > 0 && iou <= 1)) return Error{"iou: expected a number in (0, 1]"};
  if (!(conf >= 0 && conf <= 1)) return Error{"conf: expected a number in [0, 1]"};
  if (!(min_height >= 0 && std::isfinite(min_height))) {
    return Error{"min_height: expected a finite number >= 0 (px)"};
  }
  for (const auto& r : ignore_regions) {
    if (!(r.x1 >= r.x0 && r.y1 >= r.y0))
      return Error{"ignore_regions: expected x1 >= x0, y1 >= y0"};
  }
  for (double t : ablation_thresholds) {
    if (!(t >= 0 && t <= 1)) return Error{"ablation_thresholds: expected numbers in [0, 1]"};
  }
  if (match_time && match_time->count() < 0) return Error{"match_time: expected >= 0 us"};
  for (const auto& k : by) {
    if (k.empty()) return Error{"by: expected non-empty attribute names"};
  }
  return {};
}

double voc_ap(const std::vector<double>& recall, const std::vector<double>& precision) {
  std::vector<double> mrec{0.0}, mpre{0.0};
  mrec.insert(mrec.end(), recall.begin(), recall.end());
  mpre.insert(mpre.end(), precision.begin(), precision.end());
  mrec.push_back(1.0);
  mpre.push_back(0.0);
  for (std::size_t i = mpre.size() - 1; i > 0; --i) mpre[i - 1] = std::max(mpre[i - 1], mpre[i]);
  double ap = 0;
  for (std::size_t i = 1; i < mrec.size(); ++i) {
    if (mrec[i] != mrec[i - 1]) ap += (mrec[i] - mrec[i - 1]) * mpre[i];
  }
  return ap;
}

double coco_ap(const std::vector<double>& recall, const std::vector<double>& precision) {
  std::vector<double> env = precision;
  for (std::size_t i = env.size(); i-- > 1;) env[i - 1] = std::max(env[i - 1], env[i]);
  double sum = 0;
  for (int k = 0; k <= 100; ++k) {
    const double r = k / 100.0;
    const auto it = std::lower_bound(recall.begin(), recall.end(), r);
    if (it != recall.end()) sum += env[static_cast<std::size_t>(it - recall.begin())];
  }
  return sum / 101.0;
}

Evaluator::Evaluator(Params params) : p_(std::move(params)) {}

Result<Report> Evaluator::process(const Dataset& gt, const Dataset& pred) const {
  if (Status s = p_.validate(); !s) return s.error();
  Report rep;
  rep.metric = p_.metric;
  rep.iou = p_.iou;
  rep.conf = p_.conf;
  auto pairs = pair_frames(gt, pred, p_, rep.pred_frames_without_gt);
  if (!pairs) return pairs.error();
  rep.gt_frames = gt.frames.size();
  std::set<std::string> classes;
  for (const auto& fp : *pairs) {
    if (fp.pred == nullptr) ++rep.gt_frames_without_pred;
    for (const auto& o : fp.gt->objects) classes.insert(o.cls);
    if (fp.pred != nullptr) {
      for (const auto& o : fp.pred->objects) classes.insert(o.cls);
    }
  }
  rep.all = evaluate_table(*pairs, classes, Scope{}, p_);
  for (const auto& key : p_.by) {
    const bool frame_key = std::any_of(gt.frames.begin(), gt.frames.end(),
                                       [&](const Frame& f) { return f.properties.count(key) > 0; });
    std::set<std::string> values;
    for (const auto& fp : *pairs) {
      if (frame_key) {
        values.insert(value_or_unknown(fp.gt->properties, key));
        continue;
      }
      for (const auto& o : fp.gt->objects) values.insert(value_or_unknown(o.attributes, key));
      if (fp.pred == nullptr) continue;
      for (const auto& o : fp.pred->objects) values.insert(value_or_unknown(o.attributes, key));
    }
    for (const auto& v : values) {
      Scope s;
      if (frame_key) {
        s.frame_in = [key, v](const Frame& f) { return value_or_unknown(f.properties, key) == v; };
      } else {
        s.gt_in = [key, v](const Object& o) { return value_or_unknown(o.attributes, key) == v; };
        s.det_in = s.gt_in;
      }
      rep.groups[key][v] = evaluate_table(*pairs, classes, s, p_);
    }
  }
  return rep;
}

}  // namespace evfuse::eval
