#include <glob.h>

#include <filesystem>
#include <iostream>
#include <regex>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "evfuse/vision/intrinsics.hpp"

namespace evfuse::cli {

namespace {

struct IntrinsicsOptions {
  std::string images;
  std::string board;
  double square_mm = 0;
  std::string out;
  bool json = false;
};

std::vector<std::string> expand(const std::string& pattern) {
  glob_t g{};
  std::vector<std::string> out;
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0) {
    for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  }
  globfree(&g);
  return out;
}

nlohmann::json to_json(const vision::IntrinsicsResult& r, std::size_t found,
                       const std::string& out) {
  std::vector<double> k(r.camera_matrix.val, r.camera_matrix.val + 9);
  nlohmann::json rejected = nlohmann::json::array();
  for (std::size_t i = 0; i < r.rejected_images.size(); ++i) {
    rejected.push_back({{"image", r.rejected_images[i]}, {"reason", r.rejection_reasons[i]}});
  }
  return {{"images", found},
          {"used", r.used_images.size()},
          {"rejected", rejected},
          {"rms_px", r.rms_px},
          {"camera_matrix", k},
          {"distortion", r.distortion},
          {"image_width", r.image_size.width},
          {"image_height", r.image_size.height},
          {"out", out}};
}

int run(const IntrinsicsOptions& o) {
  std::smatch m;
  const std::regex board_re("^([0-9]{1,3})x([0-9]{1,3})$");
  const auto side_ok = [](int n) { return n >= 3 && n <= vision::kMaxBoardCorners; };
  if (!std::regex_match(o.board, m, board_re) || !side_ok(std::stoi(m[1])) ||
      !side_ok(std::stoi(m[2]))) {
    std::cerr << "evfuse intrinsics: --board '" << o.board
              << "': expected inner corners as COLSxROWS, each 3 to " << vision::kMaxBoardCorners
              << ", e.g. 9x6\n";
    return 2;
  }
  const cv::Size board(std::stoi(m[1]), std::stoi(m[2]));
  const auto files = expand(o.images);
  if (files.empty()) {
    std::cerr << "evfuse intrinsics: --images '" << o.images << "': no files match\n";
    return 2;
  }
  std::cerr << "intrinsics: " << files.size() << " images, board " << o.board << ", square "
            << o.square_mm << " mm" << std::endl;
  auto r = vision::calibrate_chessboard(
      files, board, o.square_mm,
      [](std::size_t done, std::size_t total, const std::string& path, bool found) {
        std::cerr << "intrinsics: image " << done << "/" << total << " "
                  << std::filesystem::path(path).filename().string() << ": "
                  << (found ? "board found" : "no board") << std::endl;
      });
  if (!r) {
    std::cerr << "evfuse intrinsics: " << r.error().message << "\n";
    return 1;
  }
  if (Status s = vision::write_intrinsics_yaml(o.out, r.value()); !s) {
    std::cerr << "evfuse intrinsics: " << s.error().message << "\n";
    return 1;
  }
  const auto j = to_json(r.value(), files.size(), o.out);
  if (o.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::cout << "RMS reprojection error " << r->rms_px << " px from " << r->used_images.size()
              << " of " << files.size() << " images; written to " << o.out << "\n";
  }
  return 0;
}

}  // namespace

void add_intrinsics(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "intrinsics", "Chessboard calibration of a camera: K, distortion and RMS to a YAML file");
  auto o = std::make_shared<IntrinsicsOptions>();
  cmd->add_option("--images", o->images, "glob of chessboard images, e.g. 'calib/*.png'")
      ->required();
  cmd->add_option("--board", o->board, "inner corners COLSxROWS, e.g. 9x6")->required();
  cmd->add_option("--square", o->square_mm, "square side, mm")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out, "output YAML (see common/vision/intrinsics.hpp)")->required();
  cmd->add_flag("--json", o->json, "print the result as JSON");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace evfuse::cli
