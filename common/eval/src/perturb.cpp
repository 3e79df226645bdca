#include "evfuse/eval/perturb.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace evfuse::eval {

namespace {

bool in_unit(double v) { return v >= 0 && v <= 1; }

/// The image extent: the metadata size, else the union of all boxes.
void extent(const io::LabelFile& f, double& w, double& h) {
  w = f.image_width;
  h = f.image_height;
  if (w > 0 && h > 0) return;
  w = h = 1;
  for (const auto& fr : f.frames) {
    for (const auto& o : fr.objects) {
      w = std::max(w, o.box.x_center + o.box.width / 2);
      h = std::max(h, o.box.y_center + o.box.height / 2);
    }
  }
}

}  // namespace

Status PerturbParams::validate() const {
  if (!in_unit(miss_rate)) return Error{"miss_rate: expected a fraction in [0, 1]"};
  if (!(jitter >= 0 && jitter <= 1)) return Error{"jitter: expected a fraction in [0, 1]"};
  if (!(false_positives >= 0 && false_positives <= 100)) {
    return Error{"false_positives: expected a mean per frame in [0, 100]"};
  }
  if (!in_unit(tp_score_min) || !in_unit(tp_score_max) || tp_score_max < tp_score_min) {
    return Error{"tp_score_min/tp_score_max: expected 0 <= min <= max <= 1"};
  }
  if (!in_unit(fp_score_min) || !in_unit(fp_score_max) || fp_score_max < fp_score_min) {
    return Error{"fp_score_min/fp_score_max: expected 0 <= min <= max <= 1"};
  }
  return {};
}

Perturber::Perturber(PerturbParams params) : p_(params) {}

io::LabelFile Perturber::process(const io::LabelFile& gt) const {
  std::mt19937_64 rng(p_.seed);
  std::uniform_real_distribution<double> u01(0, 1);
  // Both distributions need a positive parameter; a zero setting switches them off below.
  std::normal_distribution<double> normal(0, p_.jitter > 0 ? p_.jitter : 1.0);
  std::poisson_distribution<int> poisson(p_.false_positives > 0 ? p_.false_positives : 1.0);
  const auto noise = [&](std::mt19937_64& g) { return p_.jitter > 0 ? normal(g) : 0.0; };
  std::vector<const io::LabelObject*> all;
  for (const auto& fr : gt.frames) {
    for (const auto& o : fr.objects) all.push_back(&o);
  }
  double w = 0, h = 0;
  extent(gt, w, h);
  io::LabelFile out = gt;
  out.annotator = "evfuse perturb-labels";
  out.comment = "simulated detections from ground truth";
  std::uint64_t next_uid = 0;
  for (auto& fr : out.frames) {
    std::vector<io::LabelObject> dets;
    for (const auto& o : fr.objects) {
      if (u01(rng) < p_.miss_rate) continue;
      io::LabelObject d = o;
      d.uid = "d" + std::to_string(next_uid++);
      d.box.x_center += noise(rng) * o.box.width;
      d.box.y_center += noise(rng) * o.box.height;
      d.box.width = std::max(1.0, o.box.width * (1 + noise(rng)));
      d.box.height = std::max(1.0, o.box.height * (1 + noise(rng)));
      d.score = p_.tp_score_min + (p_.tp_score_max - p_.tp_score_min) * u01(rng);
      dets.push_back(std::move(d));
    }
    const int n_fp = all.empty() || p_.false_positives <= 0 ? 0 : poisson(rng);
    for (int k = 0; k < n_fp; ++k) {
      std::uniform_int_distribution<std::size_t> pick(0, all.size() - 1);
      const io::LabelObject& like = *all[pick(rng)];
      io::LabelObject d;
      d.uid = "d" + std::to_string(next_uid++);
      d.name = like.type + "_FP";
      d.type = like.type;
      d.box = {u01(rng) * w, u01(rng) * h, like.box.width, like.box.height};
      d.sensor_id = like.sensor_id;
      d.score = p_.fp_score_min + (p_.fp_score_max - p_.fp_score_min) * u01(rng);
      dets.push_back(std::move(d));
    }
    fr.objects = std::move(dets);
  }
  return out;
}

}  // namespace evfuse::eval
