// The batch job: models → broad phase → parallel face pairs → JSON Lines (ordered), resume, shards, merge.
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "progress.hpp"
#ifdef ZT_HAVE_IO
#include "zonotrace/io/write.hpp"
#endif
#include "zonotrace/batch/batch.hpp"
#include "zonotrace/batch/section.hpp"

namespace zonotrace::batch {

Shard parseShard(const std::string& s) {
  const auto slash = s.find('/');
  Shard sh;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    std::size_t u1 = 0, u2 = 0;
    sh.index = std::stoi(s.substr(0, slash), &u1);
    sh.count = std::stoi(s.substr(slash + 1), &u2);
    if (u1 != slash || u2 != s.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard must be I/N (e.g. 0/4), got '" + s + "'");
  }
  if (sh.count < 1 || sh.index < 0 || sh.index >= sh.count)
    throw std::invalid_argument("--shard I/N needs 0 <= I < N, got '" + s + "'");
  return sh;
}

std::vector<nlohmann::json> readRecords(const std::string& path, nlohmann::json* summary, nlohmann::json* header) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  std::vector<nlohmann::json> out;
  std::string line;
  std::size_t lineNo = 0;
  bool bad = false;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty()) continue;
    if (bad) throw std::runtime_error(path + ": line " + std::to_string(lineNo - 1) + " is not valid JSON");
    nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {  // allowed only as the last line: the job stopped while writing it
      bad = true;
      continue;
    }
    if (j.contains("summary")) {
      if (summary != nullptr) *summary = j["summary"];
      continue;
    }
    if (j.contains("job")) {
      if (header != nullptr) *header = j["job"];
      continue;
    }
    if (!j.contains("face_a") || !j.contains("face_b"))
      throw std::runtime_error(path + ": line " + std::to_string(lineNo) + " is not a face-pair record");
    out.push_back(std::move(j));
  }
  return out;
}

namespace {

struct Counts {
  std::uint64_t complete = 0, incomplete = 0, error = 0, curves = 0, closed = 0, isolated = 0, overlaps = 0;
  double seconds = 0;
  nlohmann::json unfinished = nlohmann::json::array();  ///< face pairs not complete: which and why
  void add(const nlohmann::json& r) {
    const std::string st = r.value("status", std::string());
    if (st == "complete") ++complete;
    else if (st == "incomplete") ++incomplete;
    else ++error;
    if (st != "complete")
      unfinished.push_back({{"face_a", r.at("face_a")}, {"face_b", r.at("face_b")}, {"status", st},
                            {"reason", r.value("error", std::string())}});
    for (const auto& c : r.at("curves")) {
      ++curves;
      if (c.value("closed", false)) ++closed;
    }
    isolated += r.value("isolated_points", nlohmann::json::array()).size();
    overlaps += r.value("overlaps", nlohmann::json::array()).size();
    seconds += r.value("seconds", 0.0);
  }
};

nlohmann::json faceErrors(const model::Model& m) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& f : m.faces())
    if (!f.error.empty()) a.push_back({{"face", f.index}, {"surface", f.surfaceType}, {"error", f.error}});
  return a;
}

/// FNV-1a over the file's bytes, as 16 hex digits (which file a job was made from, for --resume).
std::string fileDigest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t h = 1469598103934665603ull;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

std::uint64_t hashPair(int a, int b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b); }

}  // namespace

int runJob(const JobOptions& o, std::ostream& err) {
  const auto t0 = std::chrono::steady_clock::now();
  auto fail = [&](const std::string& msg) {
    err << "zonotrace batch: error: " << msg << "\n";
    return 1;
  };
  if (!(o.tolerance > 0) || !std::isfinite(o.tolerance)) return fail("--tolerance must be a finite number > 0");
  if (o.resume && o.output.empty()) return fail("--resume needs -o OUT.jsonl");
  // -o OUT.vtm / .glb / .gltf / .vtp: the records go to OUT.<ext>.jsonl (resumable), and at the end
  // OUT gets the scene: the model faces and the curves per face pair (vtp: all curves only).
  // -o OUT.step / .stp / .brep: the records go to OUT.<ext>.jsonl, and OUT gets the joined
  // section as OCCT edges (section.hpp), written before the summary (which reports it).
  std::string jsonlPath = o.output, scenePath, sectionPath;
  if (isSectionPath(o.output)) {
    sectionPath = o.output;
    jsonlPath = o.output + ".jsonl";
    // Fail now, not after the job; a file made only to find out is removed again (a stopped or
    // failed job leaves no empty section file behind).
    std::error_code ec;
    const bool existed = std::filesystem::exists(sectionPath, ec);
    {
      std::ofstream probe(sectionPath, std::ios::out | std::ios::app);
      if (!probe) return fail(sectionPath + ": cannot open for writing");
    }
    if (!existed) std::filesystem::remove(sectionPath, ec);
  }
  {
    std::string ext = std::filesystem::path(o.output).extension().string();
    for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (ext == ".vtm" || ext == ".vtp" || ext == ".glb" || ext == ".gltf") {
#ifdef ZT_HAVE_IO
      scenePath = o.output;
      jsonlPath = o.output + ".jsonl";
#else
      return fail("-o " + o.output + ": built without the writers (zonotrace::io); use .jsonl");
#endif
    }
  }
  PatchSolver solver;
  try {
    solver = makeSolver(o.engine);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  model::Model A, B;
  const bool twoModels = !o.modelB.empty() || o.transformB.has_value();
  try {
    A = model::Model::load(o.modelA);
    if (twoModels) {
      B = model::Model::load(o.modelB.empty() ? o.modelA : o.modelB);
      if (o.transformB) B.transform(*o.transformB);
    }
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  std::size_t facesLost = 0;
  for (const model::Model* m : {&A, twoModels ? &B : nullptr}) {
    if (m == nullptr) continue;
    std::size_t lost = 0;
    for (const auto& f : m->faces())
      if (!f.error.empty()) {
        ++lost;
        err << "zonotrace batch: " << m->path() << ": face " << f.index << " (" << f.surfaceType
            << ") not converted, skipped: " << f.error << "\n";
      }
    const char* consequence = o.allowPartial ? " (--allow-partial)" : " (exit status 2; --allow-partial accepts it)";
    if (lost > 0)
      err << "zonotrace batch: warning: " << m->path() << ": " << lost << " of " << m->faces().size()
          << " faces not converted; their intersections are missing from the output" << consequence << "\n";
    facesLost += lost;
    // Faces the file refers to but that never reached the model (a file cut short, dangling
    // references): nothing of them can be intersected.
    if (const model::FileLosses& fl = m->fileLosses(); fl.facesLost > 0 || fl.entitiesFailed > 0) {
      err << "zonotrace batch: warning: " << m->path() << ": " << fl.facesLost << " faces lost reading the file ("
          << fl.entitiesFailed << " entities failed to load: missing or dangling references); their intersections are "
          << "missing from the output" << consequence << "\n";
      facesLost += std::max<std::size_t>(fl.facesLost, 1);
    }
  }
  const model::Model& Bref = twoModels ? B : A;
  const BroadPhaseResult bp = broadPhase(A, twoModels ? &B : nullptr, o.tolerance);

  std::vector<std::size_t> mine;  // candidate indices of this shard
  for (std::size_t k = 0; k < bp.facePairs.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(o.shard.count)) == o.shard.index) mine.push_back(k);

  // The header: what the output is made from; --resume continues only the same job.
  nlohmann::json header;
  header["model_a"] = o.modelA;
  header["model_a_digest"] = fileDigest(o.modelA);
  header["model_b"] = twoModels ? nlohmann::json(o.modelB.empty() ? o.modelA : o.modelB) : nlohmann::json(nullptr);
  header["model_b_digest"] = twoModels ? nlohmann::json(fileDigest(o.modelB.empty() ? o.modelA : o.modelB)) : nlohmann::json(nullptr);
  header["transform_b"] = o.transformB ? nlohmann::json(*o.transformB) : nlohmann::json(nullptr);
  header["tolerance"] = o.tolerance;
  header["engine"] = toString(o.engine);
  header["work_budget"] = o.workBudget;
  header["pair_time_limit"] = o.pairTimeLimit;
  header["shard"] = std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count);

  // Output stream, resume.
  std::map<std::uint64_t, nlohmann::json> previous;
  std::ofstream file;
  std::ostream* out = &std::cout;
  if (!jsonlPath.empty()) {
    if (o.resume && std::filesystem::exists(jsonlPath)) {
      std::vector<nlohmann::json> recs;
      nlohmann::json old;
      try {
        recs = readRecords(jsonlPath, nullptr, &old);
      } catch (const std::exception& e) {
        return fail(std::string("cannot resume: ") + e.what());
      }
      if (!old.is_object())
        return fail("cannot resume: " + jsonlPath + " has no job header (not written by this version of zonotrace batch)");
      for (const auto& [key, value] : header.items())
        if (old.value(key, nlohmann::json()) != value)
          return fail("cannot resume: " + jsonlPath + " was made with " + key + " = " + old.value(key, nlohmann::json()).dump() +
                      ", this job has " + value.dump());
      std::set<std::uint64_t> allowed;
      for (std::size_t k : mine) allowed.insert(hashPair(bp.facePairs[k].faceA, bp.facePairs[k].faceB));
      for (auto& r : recs) {
        const std::uint64_t h = hashPair(r["face_a"].get<int>(), r["face_b"].get<int>());
        if (!allowed.count(h))
          return fail("cannot resume: " + jsonlPath + " holds face pair (" + r["face_a"].dump() + ", " +
                      r["face_b"].dump() + "), which is not a pair of this job (other models, options or shard?)");
        previous[h] = std::move(r);
      }
    }
    file.open(jsonlPath, std::ios::out | std::ios::trunc);
    if (!file) return fail(jsonlPath + ": cannot open for writing");
    out = &file;
  }
  *out << nlohmann::json{{"job", header}}.dump() << '\n';
  out->flush();

  std::vector<std::size_t> todo;
  Counts counts;
  for (std::size_t k : mine) {
    const auto h = hashPair(bp.facePairs[k].faceA, bp.facePairs[k].faceB);
    if (!previous.count(h)) todo.push_back(k);
  }
  std::set<std::size_t> todoSet(todo.begin(), todo.end());

  IntersectOptions io;
  io.tolerance = o.tolerance;
  io.workBudget = o.workBudget;
  io.timeLimit = o.pairTimeLimit;
  CancellationToken neverStopped;
  io.cancel = o.stop != nullptr ? o.stop : &neverStopped;
  const auto stopRequested = [&] { return io.cancel->isCancelled(); };

  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const unsigned nthreads = std::max(1u, std::min<unsigned>(o.threads > 0 ? static_cast<unsigned>(o.threads) : hw,
                                                            static_cast<unsigned>(std::max<std::size_t>(1, todo.size()))));
  // A stop (o.stop, set by SIGINT/SIGTERM in the command line): no pair is started after it, and a
  // pair it cut short is not written (it is not an answer; --resume redoes it). A pair that
  // finished complete is written even if the stop came while it ran.
  std::vector<std::optional<nlohmann::json>> slots(todo.size());
  std::vector<char> dropped(todo.size(), 0);
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::condition_variable cv;
  std::atomic<std::uint64_t> curvesSoFar{0};
  unsigned running = nthreads;  // workers still taking pairs (guarded by mu)
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < nthreads; ++t)
    pool.emplace_back([&] {
      for (;;) {
        if (stopRequested()) break;
        const std::size_t i = next.fetch_add(1);
        if (i >= todo.size()) break;
        FacePairRecord r = intersectFacePair(A, Bref, bp.facePairs[todo[i]], solver, io);
        const bool cut = stopRequested() && r.status != "complete";
        if (!cut) curvesSoFar += r.curves.size();
        nlohmann::json j = cut ? nlohmann::json() : toJson(r);
        {
          std::lock_guard<std::mutex> lock(mu);
          slots[i] = std::move(j);
          dropped[i] = cut;
        }
        cv.notify_one();
      }
      {
        std::lock_guard<std::mutex> lock(mu);
        --running;
      }
      cv.notify_all();
    });

  // The writer: records in candidate order, previous ones re-emitted in place, each flushed whole.
  ProgressReporter progress(o.progress, stderr, mine.size());
  std::uint64_t done = previous.size();
  for (const auto& [h, r] : previous) curvesSoFar += r["curves"].size();
  std::size_t nextSlot = 0, notDone = 0;
  std::vector<FacePairRecord> written;  // for the joined section
  for (std::size_t k : mine) {
    const auto h = hashPair(bp.facePairs[k].faceA, bp.facePairs[k].faceB);
    nlohmann::json rec;
    if (!todoSet.count(k)) {
      rec = previous[h];
    } else {
      std::unique_lock<std::mutex> lock(mu);
      while (!slots[nextSlot] && running > 0) {
        cv.wait_for(lock, std::chrono::milliseconds(200));
        lock.unlock();
        progress.update(done, curvesSoFar.load());
        lock.lock();
      }
      const std::size_t i = nextSlot++;
      if (!slots[i] || dropped[i]) {  // never started, or cut short by the stop
        ++notDone;
        continue;
      }
      rec = std::move(*slots[i]);
      slots[i].reset();
      ++done;
    }
    counts.add(rec);
    written.push_back(recordFromJson(rec));
    *out << rec.dump() << '\n';
    out->flush();
    progress.update(done, curvesSoFar.load());
  }
  for (auto& th : pool) th.join();
  progress.finish(done, curvesSoFar.load());

  nlohmann::json s;
  s["model_a"] = o.modelA;
  s["model_b"] = twoModels ? nlohmann::json(o.modelB.empty() ? o.modelA : o.modelB) : nlohmann::json(nullptr);
  s["transform_b"] = o.transformB ? nlohmann::json(*o.transformB) : nlohmann::json(nullptr);
  s["engine"] = toString(o.engine);
  s["tolerance"] = o.tolerance;
  s["faces_a"] = A.faces().size();
  s["faces_b"] = Bref.faces().size();
  s["patches_a"] = A.patches().size();
  s["patches_b"] = Bref.patches().size();
  s["face_errors_a"] = faceErrors(A);
  s["face_errors_b"] = faceErrors(Bref);
  s["faces_lost_in_file_a"] = A.fileLosses().facesLost;
  s["faces_lost_in_file_b"] = Bref.fileLosses().facesLost;
  s["entities_failed_a"] = A.fileLosses().entitiesFailed;
  s["entities_failed_b"] = Bref.fileLosses().entitiesFailed;
  s["allow_partial"] = o.allowPartial;
  s["all_face_pairs"] = bp.allFacePairs;
  s["all_patch_pairs"] = bp.allPatchPairs;
  s["candidate_face_pairs"] = bp.facePairs.size();
  s["candidate_patch_pairs"] = bp.candidatePatchPairs;
  s["shard"] = std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count);
  s["shards"] = 1;
  s["pairs"] = mine.size();
  s["resumed_pairs"] = previous.size();
  s["complete"] = counts.complete;
  s["incomplete"] = counts.incomplete;
  s["error"] = counts.error;
  s["curves"] = counts.curves;
  s["closed_curves"] = counts.closed;
  s["isolated_points"] = counts.isolated;
  s["overlaps"] = counts.overlaps;
  s["pair_seconds"] = counts.seconds;
  s["unfinished_pairs"] = counts.unfinished;
  // Stopped (SIGINT/SIGTERM): the pairs without a record; `--resume` does them.
  s["stopped"] = stopRequested();
  s["pairs_not_done"] = notDone;
  // The curves joined across face pairs into wires (section.hpp), and -o OUT.step / .brep.
  JoinOptions jo;
  jo.tolerance = o.tolerance;
  jo.edgeToleranceA = faceEdgeTolerances(A);
  jo.edgeToleranceB = faceEdgeTolerances(Bref);
  const auto joinStart = std::chrono::steady_clock::now();
  const Section section = joinCurves(written, jo);
  s["wires"] = toJson(section, written, jo);
  s["wires"]["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - joinStart).count();
  s["wires"]["edge_tolerances_a"] = jo.edgeToleranceA;  // for `zonotrace merge`, which joins again
  s["wires"]["edge_tolerances_b"] = jo.edgeToleranceB;
  std::string exportError;
  if (!sectionPath.empty() && !stopRequested()) {
    try {
      const ExportStats es = writeSection(A, twoModels ? &B : nullptr, o.transformB, written, section, o.tolerance, sectionPath);
      s["section_file"] = {{"path", sectionPath}, {"edges", es.edges}, {"wires", es.wires}, {"cubic_edges", es.cubicEdges},
                           {"linear_edges", es.linearEdges}, {"pcurves", es.pcurves}, {"max_deviation", es.maxDeviation},
                           {"seconds", es.seconds}};
    } catch (const std::exception& e) {
      exportError = e.what();
      s["section_file"] = {{"path", sectionPath}, {"error", exportError}};
    }
  }
  s["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {  // the process's peak resident memory (models, broad phase and every worker's face pairs)
    struct rusage ru {};
    if (getrusage(RUSAGE_SELF, &ru) == 0) s["peak_rss_mb"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
  }
  *out << nlohmann::json{{"summary", s}}.dump() << '\n';
  out->flush();
  if (!*out) return fail((jsonlPath.empty() ? std::string("stdout") : jsonlPath) + ": write failed");
  if (!exportError.empty()) return fail(exportError);
#ifdef ZT_HAVE_IO
  if (!scenePath.empty() && !stopRequested()) {
    file.close();
    std::vector<FacePairRecord> records;
    for (const auto& rj : readRecords(jsonlPath)) records.push_back(recordFromJson(rj));
    try {
      if (io::formatFromExtension(scenePath) == io::OutputFormat::Vtp) {
        // One polydata cannot hold faces and blocks: every curve of the job in one result
        // (3D points; uv_a / st_b in the faces' parameters).
        IntersectionResult all;
        all.tolerance = o.tolerance;
        if (counts.incomplete + counts.error > 0) {
          all.status = ResultStatus::Incomplete;
          all.statusReason = std::to_string(counts.incomplete + counts.error) + " face pairs incomplete or failed";
        }
        for (auto& r : records) {
          for (auto& c : r.curves) all.curves.push_back(std::move(c));
          for (auto& p : r.isolatedPoints) all.isolatedPoints.push_back(p);
        }
        all.stats.seconds = s["seconds"].get<double>();
        io::writeFile(all, io::WriteOptions{}, scenePath);
      } else {
        // The model faces tessellated and the curves per face pair (zonotrace/io/scene.hpp).
        writeScene(A, twoModels ? &B : nullptr, records, o.tolerance, s, scenePath);
      }
    } catch (const std::exception& e) {
      return fail(e.what());
    }
  }
#endif
  if (stopRequested()) {
    err << "zonotrace batch: stopped: " << done << " of " << mine.size() << " face pairs written, " << notDone
        << " not done" << (jsonlPath.empty() ? "" : " (--resume continues " + jsonlPath + ")") << "\n";
    return kExitStopped;
  }
  return (counts.incomplete + counts.error) == 0 && (facesLost == 0 || o.allowPartial) ? 0 : 2;
}

int mergeShards(const std::vector<std::string>& inputs, const std::string& output, std::ostream& err) {
  auto fail = [&](const std::string& msg) {
    err << "zonotrace merge: error: " << msg << "\n";
    return 1;
  };
  if (inputs.empty()) return fail("no shard files given");
  std::map<std::pair<int, int>, nlohmann::json> recs;
  std::vector<nlohmann::json> summaries;
  nlohmann::json mergedHeader;
  for (const auto& in : inputs) {
    nlohmann::json sum, header;
    std::vector<nlohmann::json> r;
    try {
      r = readRecords(in, &sum, &header);
    } catch (const std::exception& e) {
      return fail(e.what());
    }
    if (header.is_object()) {  // the shards of one job differ in their shard only
      header["shard"] = "merged";
      if (mergedHeader.is_null()) mergedHeader = header;
      else
        for (const auto& [key, value] : header.items())
          if (mergedHeader.value(key, nlohmann::json()) != value)
            return fail("the shards come from different jobs (their '" + key + "' differ)");
    }
    if (sum.is_null()) err << "zonotrace merge: warning: " << in << " has no summary (the shard did not finish)\n";
    else summaries.push_back(sum);
    for (auto& j : r) {
      const std::pair<int, int> key{j["face_a"].get<int>(), j["face_b"].get<int>()};
      if (recs.count(key)) return fail(in + ": face pair (" + std::to_string(key.first) + ", " + std::to_string(key.second) + ") appears in two inputs");
      recs[key] = std::move(j);
    }
  }
  if (summaries.size() > 1) {
    for (const auto& s : summaries)
      for (const char* k : {"model_a", "model_b", "tolerance", "candidate_face_pairs", "transform_b", "engine"})
        if (s.value(k, nlohmann::json()) != summaries[0].value(k, nlohmann::json()))
          return fail(std::string("the shards come from different jobs (their '") + k + "' differ)");
  }
  std::ofstream file;
  std::ostream* out = &std::cout;
  if (!output.empty()) {
    file.open(output, std::ios::out | std::ios::trunc);
    if (!file) return fail(output + ": cannot open for writing");
    out = &file;
  }
  if (mergedHeader.is_object()) *out << nlohmann::json{{"job", mergedHeader}}.dump() << '\n';
  Counts counts;
  for (const auto& [key, j] : recs) {
    counts.add(j);
    *out << j.dump() << '\n';
  }
  nlohmann::json s = summaries.empty() ? nlohmann::json::object() : summaries[0];
  std::set<std::string> shardNames;
  double seconds = 0;
  std::uint64_t resumed = 0;
  for (const auto& x : summaries) {
    shardNames.insert(x.value("shard", std::string()));
    seconds = std::max(seconds, x.value("seconds", 0.0));
    resumed += x.value("resumed_pairs", std::uint64_t{0});
  }
  s["shard"] = "merged";
  s["shards"] = shardNames.size();
  s["pairs"] = recs.size();
  s["resumed_pairs"] = resumed;
  s["complete"] = counts.complete;
  s["incomplete"] = counts.incomplete;
  s["error"] = counts.error;
  s["curves"] = counts.curves;
  s["closed_curves"] = counts.closed;
  s["isolated_points"] = counts.isolated;
  s["overlaps"] = counts.overlaps;
  s["pair_seconds"] = counts.seconds;
  s["unfinished_pairs"] = counts.unfinished;
  {  // a shard stopped early (SIGINT/SIGTERM) leaves pairs without a record
    bool stopped = false;
    std::uint64_t notDone = 0;
    for (const auto& sh : summaries) {
      stopped = stopped || sh.value("stopped", false);
      notDone += sh.value("pairs_not_done", std::uint64_t{0});
    }
    s["stopped"] = stopped;
    s["pairs_not_done"] = notDone;
  }
  s["seconds"] = seconds;  // wall time of the slowest shard
  {  // the wires of the whole job: the shards' curves joined again (with the shards' edge tolerances)
    std::vector<FacePairRecord> all;
    for (const auto& [key, j] : recs) all.push_back(recordFromJson(j));
    JoinOptions jo;
    jo.tolerance = s.value("tolerance", kDefaultTolerance);
    const nlohmann::json w0 = s.value("wires", nlohmann::json::object());
    jo.edgeToleranceA = w0.value("edge_tolerances_a", std::vector<double>{});
    jo.edgeToleranceB = w0.value("edge_tolerances_b", std::vector<double>{});
    nlohmann::json wj = toJson(joinCurves(all, jo), all, jo);
    wj["edge_tolerances_a"] = jo.edgeToleranceA;
    wj["edge_tolerances_b"] = jo.edgeToleranceB;
    s["wires"] = std::move(wj);
    s.erase("section_file");  // a shard's file holds that shard's curves only
  }
  *out << nlohmann::json{{"summary", s}}.dump() << '\n';
  out->flush();
  if (!*out) return fail("write failed");
  const auto expected = s.value("candidate_face_pairs", std::uint64_t{0});
  if (!summaries.empty() && recs.size() < expected) {
    err << "zonotrace merge: " << recs.size() << " of " << expected << " face pairs present (a shard is missing or unfinished)\n";
    return 2;
  }
  const bool facesLost = s.value("face_errors_a", nlohmann::json::array()).size() +
                              s.value("face_errors_b", nlohmann::json::array()).size() +
                              s.value("faces_lost_in_file_a", std::size_t{0}) + s.value("faces_lost_in_file_b", std::size_t{0}) +
                              s.value("entities_failed_a", std::size_t{0}) + s.value("entities_failed_b", std::size_t{0}) > 0;
  return (counts.incomplete + counts.error) == 0 && (!facesLost || s.value("allow_partial", false)) ? 0 : 2;
}

}  // namespace zonotrace::batch
