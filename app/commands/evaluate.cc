#include "app/commands/evaluate.h"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "app/commands/command.h"
#include "app/commands/option_flags.h"
#include "core/io/capture.h"
#include "core/io/track_result.h"
#include "core/io/truth.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

nlohmann::json ReadJson(const fs::path& path) {
  try {
    return nlohmann::json::parse(ReadFileToString(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string(), 0, "", fmt::format("invalid JSON: {}", e.what()));
  }
}

// Scores OUT/markers.csv (or `result_path`) against the capture's truth.
Evaluation EvaluateResult(const fs::path& capture_dir, const fs::path& result_path,
                          const EvaluationOptions& options, std::ostream& err) {
  const fs::path truth_dir = capture_dir / "truth";
  const TrackResult result = ReadMarkersCsv(result_path);
  const MarkerTrajectories truth = ReadTruthMarkers(truth_dir / "markers.csv");
  Capture capture = LoadCapture(capture_dir);
  // The rig the run tracked with: its refined poses when it refined them
  // (the ghost test projects the result's points into the cameras).
  const fs::path refined = result_path.parent_path() / "calibration_refined.toml";
  if (fs::exists(refined)) {
    std::vector<Camera> cameras = LoadCalibration(refined, capture.mm_per_unit);
    bool same = cameras.size() == capture.cameras.size();
    for (size_t c = 0; same && c < cameras.size(); ++c)
      same = cameras[c].name == capture.cameras[c].name;
    if (same) capture.cameras = std::move(cameras);
  }
  std::optional<TruthCentroids> centroids;
  if (fs::exists(truth_dir / "centroids.csv")) {
    std::vector<std::string> names;
    for (const Camera& c : capture.cameras) names.push_back(c.name);
    centroids = ReadTruthCentroids(truth_dir / "centroids.csv", names);
  }
  if (result.num_frames != capture.NumFrames()) {
    err << fmt::format("skeltrack evaluate: warning: {} has {} frames, the capture {}\n",
                       result_path.string(), result.num_frames, capture.NumFrames());
  }
  return Evaluate(result, truth, centroids ? &*centroids : nullptr, &capture, options);
}

// Side by side: every output's markers.csv scored, its evaluation.json
// written, one table.
int RunCompare(const EvaluateCommandOptions& options, std::ostream& out,
               std::ostream& err) {
  if (!options.result.empty() || !options.json.empty() || !options.model.empty()) {
    throw InputError("", 0, "--compare",
                     "side by side scores OUTPUT/markers.csv of each output; --result, "
                     "--json and --model take one output");
  }
  const fs::path capture_dir(options.capture);
  std::vector<std::string> outputs = {options.output};
  outputs.insert(outputs.end(), options.compare.begin(), options.compare.end());
  std::vector<Evaluation> runs;
  for (const std::string& output : outputs) {
    const fs::path result_path = fs::path(output) / "markers.csv";
    if (!fs::exists(result_path)) {
      throw InputError(result_path.string(), 0, "", "no track result to compare");
    }
    runs.push_back(EvaluateResult(capture_dir, result_path, options.evaluation, err));
    nlohmann::json json = ToJson(runs.back());
    json["capture"] = capture_dir.string();
    json["result"] = result_path.string();
    WriteFileAtomically(fs::path(output) / "evaluation.json", json.dump(2) + "\n");
  }
  out << fmt::format("frames {}, tolerance {} mm, {} runs side by side\n",
                     runs.front().num_frames, options.evaluation.tolerance_mm,
                     runs.size());
  out << FormatComparisonTable(outputs, runs);
  for (const std::string& output : outputs) {
    out << fmt::format("wrote {}\n", (fs::path(output) / "evaluation.json").string());
  }
  return 0;
}

}  // namespace

std::string EvaluateCommandOptions::Check() const {
  if (capture.empty()) return "a capture directory is required";
  if (output.empty()) return "a track output directory is required";
  return evaluation.Check();
}

int RunEvaluate(const EvaluateCommandOptions& options, std::ostream& out,
                std::ostream& err) {
  return RunGuarded("evaluate", err, [&]() -> int {
    if (const std::string problem = options.Check(); !problem.empty()) {
      throw InputError("", 0, "", problem);
    }
    const fs::path capture_dir(options.capture);
    const fs::path truth_dir = capture_dir / "truth";
    if (!fs::exists(truth_dir / "markers.csv")) {
      throw InputError((truth_dir / "markers.csv").string(), 0, "",
                       "no truth: evaluate needs a capture made by skeltrack simulate");
    }
    if (!options.compare.empty()) return RunCompare(options, out, err);
    const fs::path result_path = options.result.empty()
                                     ? fs::path(options.output) / "markers.csv"
                                     : fs::path(options.result);
    // With --model and no track result, only the model is scored.
    const bool have_result =
        !options.model.empty() && options.result.empty() ? fs::exists(result_path) : true;
    Evaluation evaluation;
    evaluation.options = options.evaluation;
    if (have_result) {
      evaluation = EvaluateResult(capture_dir, result_path, options.evaluation, err);
    }
    if (!options.model.empty()) {
      if (fs::exists(truth_dir / "subject.json")) {
        evaluation.model =
            EvaluateModel(ReadJson(options.model), ReadJson(truth_dir / "subject.json"));
      } else {
        evaluation.model.note =
            "no truth/subject.json (not a procedural-subject capture)";
      }
    }
    const fs::path json_path = options.json.empty()
                                   ? fs::path(options.output) / "evaluation.json"
                                   : fs::path(options.json);
    nlohmann::json json = ToJson(evaluation);
    json["capture"] = capture_dir.string();
    json["result"] = have_result ? result_path.string() : "";
    WriteFileAtomically(json_path, json.dump(2) + "\n");
    if (have_result) {
      out << FormatEvaluationTable(evaluation);
    } else {
      out << fmt::format("no track result ({}): scoring the model only\n",
                         result_path.string());
      out << (evaluation.model.available ? "" : "model: " + evaluation.model.note + "\n");
    }
    if (!have_result && evaluation.model.available) {
      out << fmt::format(
          "model: bone length error rms {:.1f} mm (max {:.1f}), marker-to-joint rms "
          "{:.1f} "
          "mm (max {:.1f}), joint centres rms {:.1f} mm over {} joints\n",
          evaluation.model.bone_rms_mm, evaluation.model.bone_max_mm,
          evaluation.model.marker_distance_rms_mm,
          evaluation.model.marker_distance_max_mm, evaluation.model.joint_centre_rms_mm,
          evaluation.model.joint_centre_samples);
    }
    out << fmt::format("wrote {}\n", json_path.string());
    return 0;
  });
}

void AddEvaluateCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<EvaluateCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "evaluate",
      "Score a track output (OUT/markers.csv) against a simulated capture's truth: "
      "correct / missing / wrong / swapped / ghost rows overall and per source, unbroken "
      "trajectories from frame 0, and a calibration model; writes OUT/evaluation.json. "
      "With several outputs (CAPTURE OUT_A OUT_B, or --compare OUT_B): each scored, "
      "side by side per marker");
  sub->add_option("capture", options->capture, "Capture directory made by simulate")
      ->required();
  sub->add_option("output", options->output, "Track output directory")->required();
  auto more_outputs = std::make_shared<std::vector<std::string>>();
  sub->add_option("more_outputs", *more_outputs,
                  "More track output directories: all side by side, per marker");
  sub->add_option("--compare", options->compare,
                  "Another track output to show side by side (repeatable)");
  sub->add_option("--result", options->result,
                  "markers.csv to score (default: OUTPUT/markers.csv)");
  sub->add_option("--model", options->model,
                  "Calibration MODEL.json to score against truth/subject.json");
  sub->add_option("--json", options->json,
                  "Where to write the scores (default: OUTPUT/evaluation.json)");
  AddRegistryOptions(sub, EvaluationOptions::Registry(), &options->evaluation, "Scoring");
  sub->callback([options, more_outputs, exit_code] {
    options->compare.insert(options->compare.begin(), more_outputs->begin(),
                            more_outputs->end());
    *exit_code = RunEvaluate(*options, std::cout, std::cerr);
  });
}

}  // namespace skeltrack
