#include "app/commands/evaluate.h"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <ostream>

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
    const fs::path result_path = options.result.empty()
                                     ? fs::path(options.output) / "markers.csv"
                                     : fs::path(options.result);
    // With --model and no track result, only the model is scored.
    const bool have_result =
        !options.model.empty() && options.result.empty() ? fs::exists(result_path) : true;
    Evaluation evaluation;
    evaluation.options = options.evaluation;
    if (have_result) {
      const TrackResult result = ReadMarkersCsv(result_path);
      const MarkerTrajectories truth = ReadTruthMarkers(truth_dir / "markers.csv");
      const Capture capture = LoadCapture(capture_dir);
      std::optional<TruthCentroids> centroids;
      if (fs::exists(truth_dir / "centroids.csv")) {
        std::vector<std::string> names;
        for (const Camera& c : capture.cameras) names.push_back(c.name);
        centroids = ReadTruthCentroids(truth_dir / "centroids.csv", names);
      }
      if (result.num_frames != capture.NumFrames()) {
        err << fmt::format(
            "skeltrack evaluate: warning: the result has {} frames, the capture {}\n",
            result.num_frames, capture.NumFrames());
      }
      evaluation = Evaluate(result, truth, centroids ? &*centroids : nullptr, &capture,
                            options.evaluation);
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
      "trajectories from frame 0, and a calibration model; writes OUT/evaluation.json");
  sub->add_option("capture", options->capture, "Capture directory made by simulate")
      ->required();
  sub->add_option("output", options->output, "Track output directory")->required();
  sub->add_option("--result", options->result,
                  "markers.csv to score (default: OUTPUT/markers.csv)");
  sub->add_option("--model", options->model,
                  "Calibration MODEL.json to score against truth/subject.json");
  sub->add_option("--json", options->json,
                  "Where to write the scores (default: OUTPUT/evaluation.json)");
  AddRegistryOptions(sub, EvaluationOptions::Registry(), &options->evaluation, "Scoring");
  sub->callback(
      [options, exit_code] { *exit_code = RunEvaluate(*options, std::cout, std::cerr); });
}

}  // namespace skeltrack
