// zonotrace._zonotrace — the nanobind layer under the Python package (python/zonotrace/).
//
// It only converts and calls the core: patches are validated by BezierPatch's own constructor
// (PatchError names the field; nanobind turns std::invalid_argument into ValueError), results are
// handed to Python as the core's own JSON (zonotrace::toJson, the text the CLI writes) and written by
// the core's writers, batch jobs are zonotrace::batch::runJob / mergeShards. Every long call releases
// the GIL and runs on a worker thread while the calling thread polls Python's signal handlers, so a
// KeyboardInterrupt cancels it through the core's CancellationToken (IntersectOptions::cancel,
// JobOptions::stop).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "zonotrace/io/write.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/search/box_pair_search.hpp"
#include "zonotrace/trace/intersect.hpp"
#ifdef ZT_PY_HAVE_BATCH
#include "zonotrace/batch/batch.hpp"
#include "zonotrace/model/model.hpp"
#endif

namespace nb = nanobind;
using namespace nb::literals;

namespace zonotrace::python {
namespace {

/// Runs `work(token)` on a new thread with the GIL released; every 50 ms the calling thread takes the
/// GIL and runs Python's signal handlers. When one raises (KeyboardInterrupt from SIGINT), the token is
/// cancelled, the work is waited for (the core stops within its deadline checks) and the Python
/// exception is re-raised. Exceptions of the work are re-thrown on the calling thread.
template <class R, class F>
R runCancellable(F&& work) {
  CancellationToken token;
  std::optional<R> out;
  std::exception_ptr error;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false, interrupted = false;
  {
    nb::gil_scoped_release release;
    std::thread worker([&] {
      try {
        out.emplace(work(&token));
      } catch (...) {
        error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mu);
        done = true;
      }
      cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(mu);
    while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
      if (interrupted) continue;  // cancelled: wait for the work to return
      lock.unlock();
      {
        nb::gil_scoped_acquire acquire;
        interrupted = PyErr_CheckSignals() != 0;  // the error stays set for this thread
      }
      if (interrupted) token.cancel();
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (interrupted) throw nb::python_error();
  if (error) std::rethrow_exception(error);
  return std::move(*out);
}

using Points = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using Weights = nb::ndarray<const double, nb::shape<-1>, nb::c_contig, nb::device::cpu>;

BezierPatch makePatch(int p, int q, Points points, std::optional<Weights> weights, const std::string& field) {
  std::vector<Vec3> pts(points.shape(0));
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {points(i, 0), points(i, 1), points(i, 2)};
  std::vector<double> w;
  if (weights) w.assign(weights->data(), weights->data() + weights->shape(0));
  return BezierPatch(p, q, std::move(pts), std::move(w), field);  // validates; PatchError names the field
}

nb::ndarray<nb::numpy, double> pointsArray(const BezierPatch& patch) {
  const auto& src = patch.points();
  auto* data = new double[src.size() * 3];
  for (std::size_t i = 0; i < src.size(); ++i)
    for (int k = 0; k < 3; ++k) data[3 * i + static_cast<std::size_t>(k)] = src[i][static_cast<std::size_t>(k)];
  nb::capsule owner(data, [](void* d) noexcept { delete[] static_cast<double*>(d); });
  return nb::ndarray<nb::numpy, double>(data, {src.size(), 3}, owner);
}

/// A result, the patches it came from (the writers draw the surfaces) and the request's budget (the
/// .vtm's search_leaves block re-runs the search as `zonotrace intersect -o x.vtm` does).
struct PyResult {
  IntersectionResult result;
  BezierPatch a, b;
  std::uint64_t budget = IntersectOptions{}.workBudget;
};

std::string resultJson(const PyResult& r, int indent) { return toJson(r.result).dump(indent); }

void writeResult(const PyResult& r, const std::string& path, std::optional<std::string> format, bool withSurfaces,
                 bool withParameterPlanes) {
  io::WriteOptions wo;
  wo.a = &r.a;
  wo.b = &r.b;
  wo.withSurfaces = withSurfaces;
  wo.withParameterPlanes = withParameterPlanes;
  wo.jsonIndent = 1;  // as `zonotrace intersect -o x.json`
  const io::OutputFormat f = format ? io::formatFromString(*format) : io::formatFromExtension(path);
  nb::gil_scoped_release release;
  if (f == io::OutputFormat::Vtm) {  // as the CLI: the box pairs the certified search kept
    SearchOptions so;
    so.tolerance = r.result.tolerance;
    so.workBudget = r.budget;
    for (const Leaf& leaf : findCandidatePairs(r.a, r.b, so).leaves) wo.searchLeaves.push_back(leaf.pair);
  }
  io::writeFile(r.result, f, wo, path);
}

PyResult intersectPatches(const BezierPatch& a, const BezierPatch& b, double tolerance, std::uint64_t budget,
                          double timeout, bool splines) {
  if (budget == 0) throw std::invalid_argument("budget: must be at least 1");
  if (!(timeout >= 0)) throw std::invalid_argument("timeout: must be >= 0 seconds (0: none)");
  IntersectOptions opt;
  opt.tolerance = tolerance;
  opt.workBudget = budget;
  opt.timeLimit = timeout;
  opt.splines = splines;
  PyResult r = runCancellable<PyResult>([&](const CancellationToken* token) {
    IntersectOptions o = opt;
    o.cancel = token;
    PyResult out{intersect(a, b, o), a, b, budget};  // intersect validates the tolerance (std::invalid_argument)
    return out;
  });
  return r;
}

#ifdef ZT_PY_HAVE_BATCH
struct JobOutcome {
  int exitStatus = 0;
  std::string log;  ///< what the job wrote to its error stream
};

/// A batch job (zonotrace::batch::runJob) on its own thread: start(), wait(seconds), cancel().
/// The Python generator (zonotrace.batch) reads the records from the output file while it runs.
class PyJob {
 public:
  explicit PyJob(batch::JobOptions o) : options_(std::move(o)) { options_.stop = &stop_; }
  ~PyJob() {
    if (thread_.joinable()) {
      stop_.cancel();
      thread_.join();
    }
  }
  PyJob(const PyJob&) = delete;
  PyJob& operator=(const PyJob&) = delete;

  void start() {
    if (thread_.joinable()) throw std::runtime_error("the job was already started");
    thread_ = std::thread([this] {
      std::ostringstream err;
      int rc = 1;
      try {
        rc = batch::runJob(options_, err);
      } catch (const std::exception& e) {
        err << "zonotrace batch: error: " << e.what() << "\n";
      }
      std::lock_guard<std::mutex> lock(mu_);
      outcome_ = JobOutcome{rc, err.str()};
      cv_.notify_all();
    });
  }
  /// Waits up to `seconds` (negative: until the end) with the GIL released; true when finished.
  bool wait(double seconds) {
    nb::gil_scoped_release release;
    std::unique_lock<std::mutex> lock(mu_);
    if (seconds < 0) cv_.wait(lock, [&] { return outcome_.has_value(); });
    else cv_.wait_for(lock, std::chrono::duration<double>(seconds), [&] { return outcome_.has_value(); });
    return outcome_.has_value();
  }
  void cancel() { stop_.cancel(); }
  bool finished() {
    std::lock_guard<std::mutex> lock(mu_);
    return outcome_.has_value();
  }
  int exitStatus() {
    std::lock_guard<std::mutex> lock(mu_);
    if (!outcome_) throw std::runtime_error("the job has not finished");
    return outcome_->exitStatus;
  }
  std::string log() {
    std::lock_guard<std::mutex> lock(mu_);
    return outcome_ ? outcome_->log : std::string();
  }

 private:
  batch::JobOptions options_;
  CancellationToken stop_;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::optional<JobOutcome> outcome_;
};

batch::JobOptions jobOptions(const std::string& modelA, const std::string& modelB,
                             std::optional<std::vector<double>> transformB, double tolerance, std::uint64_t budget,
                             double pairTimeLimit, int threads, int shardIndex, int shardCount, bool resume,
                             const std::string& output, const std::string& engine, bool allowPartial,
                             const std::string& progress) {
  batch::JobOptions o;
  o.modelA = modelA;
  o.modelB = modelB;
  if (transformB) {
    if (transformB->size() != 12)
      throw std::invalid_argument("transform_b: needs 12 numbers (3x4 row-major [R|t]), got " +
                                  std::to_string(transformB->size()));
    model::AffineMap m{};
    for (std::size_t i = 0; i < 12; ++i) {
      if (!std::isfinite((*transformB)[i]))
        throw std::invalid_argument("transform_b[" + std::to_string(i) + "]: must be a finite number");
      m[i] = (*transformB)[i];
    }
    o.transformB = m;
  }
  if (!(tolerance > 0)) throw std::invalid_argument("tolerance: must be a finite number > 0");
  if (budget == 0) throw std::invalid_argument("budget: must be at least 1");
  if (!(pairTimeLimit >= 0)) throw std::invalid_argument("pair_time_limit: must be >= 0 seconds (0: none)");
  if (threads < 0) throw std::invalid_argument("threads: must be >= 0 (0: all cores)");
  if (shardCount < 1 || shardIndex < 0 || shardIndex >= shardCount)
    throw std::invalid_argument("shard: needs 0 <= index < count, got " + std::to_string(shardIndex) + "/" +
                                std::to_string(shardCount));
  o.tolerance = tolerance;
  o.workBudget = budget;
  o.pairTimeLimit = pairTimeLimit;
  o.threads = threads;
  o.shard = batch::Shard{shardIndex, shardCount};
  o.resume = resume;
  o.output = output;
  try {
    o.engine = batch::parseEngine(engine);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("engine: ") + e.what());
  }
  try {
    o.progress = batch::parseProgressMode(progress);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("progress: ") + e.what());
  }
  o.allowPartial = allowPartial;
  return o;
}

nb::dict faceInfo(const model::FaceInfo& f) {
  nb::dict d;
  d["index"] = f.index;
  d["surface"] = f.surfaceType;
  d["patches"] = f.patches.size();
  d["error"] = f.error;
  d["trimmed"] = f.trimmed;
  return d;
}
#endif

}  // namespace
}  // namespace zonotrace::python

NB_MODULE(_zonotrace, m) {
  using namespace zonotrace;
  using namespace zonotrace::python;
  m.doc() = "The C++ core of zonotrace (use the package `zonotrace`, not this module).";
  m.attr("version") = ZT_VERSION;
  m.attr("default_tolerance") = kDefaultTolerance;
  m.attr("default_budget") = IntersectOptions{}.workBudget;
  m.attr("max_degree") = kMaxDegree;

  nb::class_<BezierPatch>(m, "Patch")
      .def(nb::init<>())
      .def_prop_ro("degree_u", &BezierPatch::degreeU)
      .def_prop_ro("degree_v", &BezierPatch::degreeV)
      .def_prop_ro("is_rational", &BezierPatch::isRational)
      .def_prop_ro("weights", [](const BezierPatch& p) { return p.weights(); })
      .def("points", &pointsArray)
      .def("evaluate",
           [](const BezierPatch& p, double u, double v) {
             const Vec3 x = p.evaluate(u, v);
             return std::vector<double>{x[0], x[1], x[2]};
           })
      .def("json", [](const BezierPatch& p) { return patchToJson(p).dump(); });
  m.def("make_patch", &makePatch, "p"_a, "q"_a, "points"_a, "weights"_a.none(), "field"_a);
  m.def("patch_from_json",
        [](const std::string& text, const std::string& field) {
          return patchFromJson(nlohmann::json::parse(text), field);
        },
        "text"_a, "field"_a);
  m.def("read_case",
        [](const std::string& path) {
          const IntersectionCase c = readCaseFile(path);
          return nb::make_tuple(c.a, c.b, c.tolerance, c.name);
        },
        "path"_a);

  nb::class_<PyResult>(m, "Result")
      .def("json", &resultJson, "indent"_a = -1)
      .def("write", &writeResult, "path"_a, "format"_a.none() = nb::none(), "with_surfaces"_a = false,
           "with_parameter_planes"_a = false);
  m.def("intersect", &intersectPatches, "a"_a, "b"_a, "tolerance"_a, "budget"_a, "timeout"_a, "splines"_a);

#ifdef ZT_PY_HAVE_BATCH
  m.attr("have_batch") = true;
  nb::class_<model::Model>(m, "Model")
      .def_static("load", [](const std::string& path) {
        nb::gil_scoped_release release;  // the reader runs in a child process; may take a while
        return model::Model::load(path);
      })
      .def_prop_ro("path", &model::Model::path)
      .def_prop_ro("kind", &model::Model::kind)
      .def_prop_ro("face_count", [](const model::Model& x) { return x.faces().size(); })
      .def_prop_ro("patch_count", [](const model::Model& x) { return x.patches().size(); })
      .def_prop_ro("converted_face_count", &model::Model::convertedFaceCount)
      .def("faces",
           [](const model::Model& x) {
             nb::list l;
             for (const auto& f : x.faces()) l.append(faceInfo(f));
             return l;
           })
      .def("patch", [](const model::Model& x, std::size_t i) {
        if (i >= x.patches().size()) throw nb::index_error("patch index out of range");
        return x.patches()[i].patch;
      });
  nb::class_<PyJob>(m, "Job")
      .def("__init__",
           [](PyJob* self, const std::string& a, const std::string& b, std::optional<std::vector<double>> t,
              double tol, std::uint64_t budget, double limit, int threads, int si, int sc, bool resume,
              const std::string& out, const std::string& engine, bool partial, const std::string& progress) {
             new (self) PyJob(jobOptions(a, b, std::move(t), tol, budget, limit, threads, si, sc, resume, out,
                                         engine, partial, progress));
           },
           "model_a"_a, "model_b"_a, "transform_b"_a.none(), "tolerance"_a, "budget"_a, "pair_time_limit"_a,
           "threads"_a, "shard_index"_a, "shard_count"_a, "resume"_a, "output"_a, "engine"_a, "allow_partial"_a,
           "progress"_a)
      .def("start", &PyJob::start)
      .def("wait", &PyJob::wait, "seconds"_a)
      .def("cancel", &PyJob::cancel)
      .def_prop_ro("finished", &PyJob::finished)
      .def_prop_ro("exit_status", &PyJob::exitStatus)
      .def_prop_ro("log", &PyJob::log);
  m.def("merge_shards",
        [](const std::vector<std::string>& inputs, const std::string& output) {
          std::ostringstream err;
          int rc = 0;
          {
            nb::gil_scoped_release release;
            rc = batch::mergeShards(inputs, output, err);
          }
          return nb::make_tuple(rc, err.str());
        },
        "inputs"_a, "output"_a);
#else
  m.attr("have_batch") = false;
#endif
}
