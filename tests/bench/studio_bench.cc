// The studio's frame step on the bundled demo (karate): what a user waits for
// when pressing the right arrow or playing. The bar is under 50 ms per
// step. Needs a display with OpenGL: run under xvfb-run (dev.sh bench does).
#include <benchmark/benchmark.h>

#include <QApplication>
#include <QSignalSpy>
#include <memory>

#include "ui/main_window.h"
#include "ui/studio_paths.h"

namespace {

// Made on first use and destroyed in main() before the QApplication.
std::unique_ptr<skeltrack::ui::MainWindow> g_window;
bool g_tried = false;

skeltrack::ui::MainWindow* DemoWindow() {
  if (g_tried) return g_window.get();
  g_tried = true;
  g_window = [] {
    auto w = std::make_unique<skeltrack::ui::MainWindow>();
    w->resize(1600, 1000);
    w->show();
    const std::filesystem::path demo = skeltrack::ui::DemoCaptureDir("karate");
    if (demo.empty()) return std::unique_ptr<skeltrack::ui::MainWindow>();
    QSignalSpy loaded(w.get(), &skeltrack::ui::MainWindow::Loaded);
    w->OpenPath(demo);
    if (!loaded.wait(120000) || !w->result())
      return std::unique_ptr<skeltrack::ui::MainWindow>();
    return w;
  }();
  return g_window.get();
}

// One step forward and a full redraw of every camera view, the 3-D view and
// the timeline, as the arrow key does.
void BM_StudioFrameStep(benchmark::State& state) {
  skeltrack::ui::MainWindow* window = DemoWindow();
  if (window == nullptr) {
    state.SkipWithError("the demo capture was not found or did not load");
    return;
  }
  const int num_frames = window->capture()->capture.NumFrames();
  int steps = 0;
  for (auto _ : state) {
    if (window->display_state().frame + 1 >= num_frames) window->SetFrame(0);
    window->StepFrames(1);
    benchmark::DoNotOptimize(window->RedrawNow());
    QApplication::processEvents();
    ++steps;
  }
  state.counters["steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StudioFrameStep)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  g_window.reset();
  return 0;
}
