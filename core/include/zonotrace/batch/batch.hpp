#pragma once
// The batch job: intersect every face pair of one model (a B-rep self-check) or of two models
// (every face of A with every face of B) that can meet.
//
// Flow: broad phase on patch bounding boxes (CGAL box_intersection_d) → candidate face pairs,
// each with its candidate patch pairs → per face pair, in parallel: the engine per patch pair,
// curves mapped to the faces' own (u,v), stitched across neighbouring patches, clipped to both
// faces' trims → one JSON Lines record per face pair, written in candidate order (so the file
// does not depend on the thread count), then one summary record.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "zonotrace/model/model.hpp"
#include "zonotrace/result/intersection_result.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zonotrace::batch {

// ---- broad phase ---------------------------------------------------------------------------
struct FacePairCandidates {
  int faceA = -1, faceB = -1;
  std::vector<std::pair<std::size_t, std::size_t>> patchPairs;  ///< (patch of A, patch of B), sorted
};

struct BroadPhaseResult {
  std::vector<FacePairCandidates> facePairs;  ///< sorted by (faceA, faceB)
  std::uint64_t allFacePairs = 0, allPatchPairs = 0, candidatePatchPairs = 0;
  double seconds = 0;
};

/// Patch boxes (control-point hulls, padded by `pad`) intersected with CGAL's box_intersection_d.
/// `b == nullptr`: one model, pairs of distinct faces (faceA < faceB).
BroadPhaseResult broadPhase(const model::Model& a, const model::Model* b, double pad);

// ---- one face pair -------------------------------------------------------------------------
/// The engine for one patch pair (parameters in [0,1]²).
using PatchSolver = std::function<IntersectionResult(const BezierPatch&, const BezierPatch&, const IntersectOptions&)>;

enum class Engine { Zonotrace, Occt };
Engine parseEngine(const std::string& s);   ///< "zonotrace" | "occt"; throws std::invalid_argument
const char* toString(Engine e);
PatchSolver makeSolver(Engine e);

struct FacePairRecord {
  int faceA = -1, faceB = -1;
  std::string status = "complete";  ///< complete | incomplete | error
  std::string error;                ///< why incomplete or error; empty when complete
  std::vector<IntersectionCurve> curves;  ///< uvA / stB in the faces' own parameters
  /// Per curve: the patch pairs (indices into the models' patches) it was stitched from.
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> curveSources;
  std::vector<IsolatedPoint> isolatedPoints;
  /// Where the two faces coincide: one region per patch pair that found one (the engine's overlap
  /// outlines, outer boundary, one in each face's own parameters, not matched vertex by vertex;
  /// regions of neighbouring patch pairs are not merged). The faces' trims are not cut into a polygon: a region is kept when one of
  /// its vertices or its centroid is inside both trims.
  std::vector<OverlapRegion> overlaps;
  std::vector<std::pair<std::size_t, std::size_t>> overlapSources;  ///< per region: its patch pair
  double seconds = 0;
};

/// Runs the engine on every candidate patch pair, maps to face parameters, stitches, clips to trims.
/// `options.timeLimit` (seconds, 0: none) and `options.workBudget` hold for the face pair as a
/// whole: each patch pair gets an even share of what is left, and a face pair that reaches either ends
/// `incomplete` with the reason and the number of patch pairs not finished or not started.
FacePairRecord intersectFacePair(const model::Model& a, const model::Model& b, const FacePairCandidates& c,
                                 const PatchSolver& solver, const IntersectOptions& options);

nlohmann::json toJson(const FacePairRecord& r);
FacePairRecord recordFromJson(const nlohmann::json& j);

// ---- the job -------------------------------------------------------------------------------
enum class ProgressMode { Auto, Bar, Json, None };
ProgressMode parseProgressMode(const std::string& s);  ///< throws std::invalid_argument

struct Shard {
  int index = 0, count = 1;
};
Shard parseShard(const std::string& s);  ///< "I/N" with 0 <= I < N; throws std::invalid_argument

struct JobOptions {
  std::string modelA, modelB;                 ///< modelB empty: one-model check
  std::optional<model::AffineMap> transformB;  ///< applied to B (or to the copy of A when B is A)
  double tolerance = kDefaultTolerance;
  std::uint64_t workBudget = 4'000'000;       ///< work units per face pair (shared by its patch pairs)
  double pairTimeLimit = 10;                  ///< seconds per face pair (0: none); then incomplete
  int threads = 0;                            ///< 0: hardware concurrency
  ProgressMode progress = ProgressMode::Auto;
  Shard shard;
  bool resume = false;
  std::string output;                         ///< .jsonl path, or empty for stdout
  Engine engine = Engine::Zonotrace;
  /// Faces that could not be converted to patches are skipped either way (one warning line each
  /// and one with their count on `err`, listed in the summary); false: they make the exit status 2.
  bool allowPartial = false;
  /// Set (from any thread, or a signal handler: a lock-free atomic store) to stop the job: no face
  /// pair is started after it, the running ones are cancelled and not written (a pair that still
  /// finished complete is), the records done are flushed and the summary says "stopped": true with
  /// "pairs_not_done"; `resume` then continues the file. Null: never stopped.
  const CancellationToken* stop = nullptr;
};

/// runJob's status after a stop (JobOptions::stop). The command line exits 128 + the signal's
/// number instead (130 for SIGINT, 143 for SIGTERM), as shells and job schedulers expect.
inline constexpr int kExitStopped = 3;

/// Runs the job. Exit status: 0 every pair complete (and every face converted, or allowPartial),
/// 2 some pair incomplete or failed, or some face not converted without allowPartial,
/// kExitStopped (3) stopped before the end, 1 a fatal error (bad file, bad options) after one
/// clear line on `err`.
int runJob(const JobOptions& options, std::ostream& err);

/// The picture of a job: the faces of `a` (and of `b`, null for a one-model job) tessellated for
/// display (chord deflection 1e-3 of the models' size; STEP faces with their trims, also faces that
/// were not converted; subdivision faces as their patches) and the records' curves grouped by face
/// pair, written to `path` as .vtm, .glb or .gltf (layout: zonotrace/io/scene.hpp; blocks / nodes
/// "model_a", "model_b", "curves"). `summary` goes to the glTF asset extras. Not thread-safe
/// (OCCT meshing stores into the models' faces). Throws std::runtime_error with the reason, also
/// when the library was built without the writers (zonotrace::io).
void writeScene(const model::Model& a, const model::Model* b, const std::vector<FacePairRecord>& records,
                double tolerance, const nlohmann::json& summary, const std::string& path);

/// Joins shard outputs into one file (records sorted by face pair, one summary). Exit status as runJob.
int mergeShards(const std::vector<std::string>& inputs, const std::string& output, std::ostream& err);

/// Reads the complete records of a JSON Lines output (a cut-off last line is ignored). The first
/// line of a job's output is its header {"job": {...}}: the models (paths and a digest of their
/// bytes), transform, tolerance, engine, budget, time limit and shard it was made with; `--resume`
/// refuses (exit 1, naming the option) an output whose header differs from the job's.
std::vector<nlohmann::json> readRecords(const std::string& path, nlohmann::json* summary = nullptr,
                                        nlohmann::json* header = nullptr);

}  // namespace zonotrace::batch
