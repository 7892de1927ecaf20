// `zonotrace batch` and `zonotrace merge`: parse, validate, call zonotrace::batch.
#include <csignal>
#include <iostream>

#include "commands.hpp"
#ifdef ZT_HAVE_BATCH  // built with -DZT_BUILD_BATCH=ON (zonotrace::batch linked into the CLI)
#include "zonotrace/batch/batch.hpp"
#endif

namespace zonotrace::cli {

#ifndef ZT_HAVE_BATCH
void addBatchCommand(CLI::App&, int&) {}
#else

// SIGINT / SIGTERM stop the job cleanly (JobOptions::stop): the handler only stores two lock-free
// atomics, which is async-signal-safe. SA_RESETHAND: a second signal ends the process at once.
namespace {
CancellationToken gStop;
volatile std::sig_atomic_t gSignal = 0;
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void onStopSignal(int sig) {
  gSignal = sig;
  gStop.cancel();
}

class StopOnSignals {
 public:
  StopOnSignals() {
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, &oldInt_);
    sigaction(SIGTERM, &sa, &oldTerm_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &oldInt_, nullptr);
    sigaction(SIGTERM, &oldTerm_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction oldInt_ {}, oldTerm_ {};
};
}  // namespace

void addBatchCommand(CLI::App& app, int& exitCode) {
  struct Args {
    std::vector<std::string> models;
    std::string output, progress = "auto", shard = "0/1", transform, engine;
    double tolerance = kDefaultTolerance;
    int threads = 0;
    std::uint64_t budget = 4'000'000;
    double pairTimeLimit = 10;
    bool resume = false, allowPartial = false;
    std::vector<std::string> shards;
    std::string mergeOut;
  };
  auto args = std::make_shared<Args>();
  CLI::App* b = app.add_subcommand(
      "batch",
      "Intersect every face pair of a model (B-rep check) or of two models that can meet.\n"
      "Models: STEP (.step/.stp) or Catmull-Clark control meshes (.obj/.off). Output: JSON Lines,\n"
      "one record per candidate face pair, then a summary. Exit 0: every pair complete; 2: some\n"
      "pair incomplete or failed, or some face not converted (without --allow-partial); 1: bad input;\n"
      "130 / 143: stopped by SIGINT / SIGTERM (finished pairs and a summary written; --resume goes on).\n"
      "The summary's \"wires\": the curves joined across neighbouring face pairs (ends within\n"
      "5 tol + 2 x the faces' edge tolerances meet, and ends on trims left alone that are each other's\n"
      "nearest within 100 tol more; three or more ends at a point are a junction, never joined\n"
      "through), each wire with its pieces and face pairs, and \"gaps\": free ends nearer than 100 x\n"
      "their join distance, not joined (zonotrace/batch/section.hpp).");
  b->add_option("models", args->models, "A [B]: one model (all pairs of distinct faces) or two (A x B)")
      ->required()
      ->expected(1, 2);
  b->add_option("-o,--output", args->output,
                "output file OUT.jsonl (default: stdout); OUT.vtm / OUT.glb / OUT.gltf: the records go to "
                "OUT.<ext>.jsonl and OUT gets the faces tessellated and the curves per face pair (OUT.vtp: "
                "the curves only); OUT.step / OUT.stp / OUT.brep: the records go to OUT.<ext>.jsonl and OUT "
                "gets the section: the curves joined across faces into wires, one B-spline edge per face "
                "pair's piece (pcurves on the faces in .brep). The summary lists the wires either way");
  b->add_option("--tolerance", args->tolerance, "absolute 3D tolerance")->check(CLI::PositiveNumber);
  b->add_option("--threads", args->threads, "worker threads (0: all cores); the output does not depend on it")
      ->check(CLI::NonNegativeNumber);
  b->add_option("--progress", args->progress, "auto (a bar on a terminal, nothing otherwise) | bar | json | none")
      ->check(CLI::IsMember({"auto", "bar", "json", "none"}));
  b->add_option("--shard", args->shard, "I/N: do the I-th of N deterministic parts of the pairs (0-based)");
  b->add_flag("--resume", args->resume, "continue OUT.jsonl: keep its finished pairs, do the rest");
  b->add_option("--transform-b", args->transform,
                "twelve comma-separated numbers, 3x4 row-major [R|t] (x' = R x + t), applied to B "
                "(with one model: B is a moved copy of A)");
  b->add_option("--budget", args->budget, "work budget per face pair (box pairs and root-isolation steps, shared by its patch pairs)")->check(countOption());
  b->add_option("--pair-time-limit", args->pairTimeLimit,
                "seconds per face pair (all its patch pairs) before it ends incomplete with reason "
                "'time limit' (0: none; default 10)")
      ->check(secondsOption());
  b->add_flag("--allow-partial", args->allowPartial,
              "exit 0 even when some faces could not be converted (they are skipped, warned about and "
              "listed in the summary either way)");
  args->engine = "zonotrace";
  b->add_option("--engine", args->engine, "zonotrace (certified) | occt (OpenCASCADE GeomInt_IntSS reference)")
      ->check(CLI::IsMember({"zonotrace", "occt"}))
      ->capture_default_str();
  b->callback([args, &exitCode] {
    try {
      batch::JobOptions o;
      o.modelA = args->models.at(0);
      if (args->models.size() > 1) o.modelB = args->models[1];
      o.tolerance = args->tolerance;
      o.threads = args->threads;
      o.workBudget = args->budget;
      o.pairTimeLimit = args->pairTimeLimit;
      o.progress = batch::parseProgressMode(args->progress);
      o.shard = batch::parseShard(args->shard);
      o.resume = args->resume;
      o.allowPartial = args->allowPartial;
      o.output = args->output;
      o.engine = batch::parseEngine(args->engine);
      if (!args->transform.empty()) o.transformB = model::parseAffineMap(args->transform);
      o.stop = &gStop;
      const StopOnSignals handlers;
      exitCode = batch::runJob(o, std::cerr);
      if (exitCode == batch::kExitStopped && gSignal != 0) exitCode = 128 + gSignal;
    } catch (const std::exception& e) {
      std::cerr << "zonotrace batch: error: " << e.what() << "\n";
      exitCode = 1;
    }
  });

  CLI::App* m = app.add_subcommand("merge", "Join the outputs of `zonotrace batch --shard I/N` into one file.");
  m->add_option("shards", args->shards, "shard outputs (.jsonl)")->required();
  m->add_option("-o,--output", args->mergeOut, "merged output (default: stdout)");
  m->callback([args, &exitCode] { exitCode = batch::mergeShards(args->shards, args->mergeOut, std::cerr); });
}
#endif

}  // namespace zonotrace::cli
