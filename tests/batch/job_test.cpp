// The job: determinism over threads, shards + merge, resume, progress, bad input.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepPrimAPI_MakeTorus.hxx>
#include <gp_Ax3.hxx>
#include <gp_Pln.hxx>
#include <BRep_Builder.hxx>
#include <Geom_OffsetSurface.hxx>
#include <Geom_Plane.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Writer.hxx>
#include <TopoDS_Compound.hxx>

#include "batch_support.hpp"
#include "support/polygon_area.hpp"
#include "zonotrace/model/model.hpp"

using namespace zonotrace;
using zt_test::runCli;
using zt_test::scratch;

namespace {

// The box against a moved, rotated cylinder: a two-model job with curves on several face pairs.
const std::string kMove = "0.8,-0.6,0,0.9,0.6,0.8,0,0.7,0,0,1,-0.5";

std::string job(const std::string& out, const std::string& extra = "") {
  return "batch " + zt_test::boxStep() + " " + zt_test::cylinderStep() + " --engine occt --progress none --transform-b " +
         kMove + " -o " + out + " " + extra;
}

TEST(BatchBroadPhase, FewerCandidatesThanAllPairs) {
  const model::Model a = model::Model::load(zt_test::boxStep());
  const batch::BroadPhaseResult self = batch::broadPhase(a, nullptr, 1e-6);
  EXPECT_EQ(self.allFacePairs, 15u);
  // A box: the 12 edge-adjacent pairs touch; the 3 opposite pairs are 1+ apart.
  EXPECT_EQ(self.facePairs.size(), 12u);
  for (const auto& fp : self.facePairs) {
    EXPECT_LT(fp.faceA, fp.faceB);
    EXPECT_EQ(a.adjacency(fp.faceA, fp.faceB), 2);
  }
}

TEST(BatchJob, OutputDoesNotDependOnThreadCount) {
  const auto o1 = scratch("t1.jsonl").string(), o2 = scratch("t2.jsonl").string();
  ASSERT_EQ(runCli(job(o1, "--threads 1"), "t1").status, 0);
  ASSERT_EQ(runCli(job(o2, "--threads 3"), "t2").status, 0);
  const auto r1 = zt_test::recordsWithoutTiming(o1), r2 = zt_test::recordsWithoutTiming(o2);
  ASSERT_FALSE(r1.empty());
  EXPECT_EQ(r1, r2);
  std::size_t curves = 0;
  for (const auto& r : r1) curves += r["curves"].size();
  EXPECT_GT(curves, 0u);
  nlohmann::json sum;
  batch::readRecords(o1, &sum);
  EXPECT_EQ(sum["pairs"].get<std::size_t>(), r1.size());
  EXPECT_LT(sum["candidate_face_pairs"].get<int>(), sum["all_face_pairs"].get<int>());
}

TEST(BatchJob, ShardsMergedEqualOneRun) {
  const auto whole = scratch("whole.jsonl").string();
  ASSERT_EQ(runCli(job(whole), "whole").status, 0);
  // Three shard processes at once, as an Indexed Job would run them.
  std::string cmd;
  std::vector<std::string> parts;
  for (int i = 0; i < 3; ++i) {
    parts.push_back(scratch("shard" + std::to_string(i) + ".jsonl").string());
    cmd += std::string(ZT_CLI_PATH) + " " + job(parts.back(), "--shard " + std::to_string(i) + "/3") + " 2>/dev/null & ";
  }
  cmd += "wait";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto merged = scratch("merged.jsonl").string();
  ASSERT_EQ(runCli("merge " + parts[0] + " " + parts[1] + " " + parts[2] + " -o " + merged, "merge").status, 0);
  EXPECT_EQ(zt_test::recordsWithoutTiming(merged), zt_test::recordsWithoutTiming(whole));
  // The wires are joined again over all shards' curves: those of the one run.
  nlohmann::json sumWhole, sumMerged;
  batch::readRecords(whole, &sumWhole);
  batch::readRecords(merged, &sumMerged);
  sumWhole["wires"].erase("seconds");
  ASSERT_TRUE(sumMerged.contains("wires"));
  EXPECT_GT(sumWhole["wires"]["count"].get<int>(), 0);
  EXPECT_EQ(sumMerged["wires"], sumWhole["wires"]);
  // A missing shard is reported (exit 2), not silently accepted.
  EXPECT_EQ(runCli("merge " + parts[0] + " " + parts[1] + " -o " + scratch("partial.jsonl").string(), "merge2").status, 2);
  // The same shard twice is an error.
  EXPECT_EQ(runCli("merge " + parts[0] + " " + parts[0], "merge3").status, 1);
}

TEST(BatchJob, ResumeAfterAStopContinuesWithoutRedoing) {
  const auto whole = scratch("r_whole.jsonl").string();
  ASSERT_EQ(runCli(job(whole), "r_whole").status, 0);
  std::ifstream in(whole);
  std::string all((std::istreambuf_iterator<char>(in)), {});
  // A job stopped in the middle of writing a record: keep 45% of the bytes.
  const auto cut = scratch("r_cut.jsonl").string();
  std::ofstream(cut, std::ios::binary) << all.substr(0, all.size() * 45 / 100);
  const std::size_t kept = batch::readRecords(cut).size();
  ASSERT_GT(kept, 0u);
  ASSERT_EQ(runCli(job(cut, "--resume"), "r_resume").status, 0);
  EXPECT_EQ(zt_test::recordsWithoutTiming(cut), zt_test::recordsWithoutTiming(whole));
  nlohmann::json sum;
  batch::readRecords(cut, &sum);
  EXPECT_EQ(sum["resumed_pairs"].get<std::size_t>(), kept);
  // Resuming a finished file redoes nothing.
  ASSERT_EQ(runCli(job(cut, "--resume"), "r_resume2").status, 0);
  batch::readRecords(cut, &sum);
  EXPECT_EQ(sum["resumed_pairs"].get<std::size_t>(), sum["pairs"].get<std::size_t>());
  // A file from another job is refused.
  const auto other = scratch("r_other.jsonl").string();
  ASSERT_EQ(runCli("batch " + zt_test::boxStep() + " --engine occt --progress none -o " + other, "r_other").status, 0);
  EXPECT_EQ(runCli(job(other, "--resume"), "r_refuse").status, 1);
  // The same models with other options: refused, naming the option (the header record holds them).
  for (const std::string& change : {std::string("--tolerance 1e-5"), std::string("--shard 0/2"), std::string("--budget 1000"),
                                    std::string("--pair-time-limit 3")}) {
    const auto r = runCli(job(cut, "--resume " + change), "r_opts");
    EXPECT_EQ(r.status, 1) << change;
    EXPECT_NE(r.err.find("cannot resume"), std::string::npos) << r.err;
  }
  {  // a different B file at the same path (its bytes changed): refused
    const auto copy = scratch("r_cyl_copy.step").string();
    std::filesystem::copy_file(zt_test::cylinderStep(), copy, std::filesystem::copy_options::overwrite_existing);
    const auto o2 = scratch("r_digest.jsonl").string();
    const std::string base = "batch " + zt_test::boxStep() + " " + copy + " --engine occt --progress none --transform-b " + kMove + " -o " + o2;
    ASSERT_EQ(runCli(base, "r_digest1").status, 0);
    std::ofstream(copy, std::ios::app) << "\n";  // same model, other bytes
    const auto r = runCli(base + " --resume", "r_digest2");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("model_b_digest"), std::string::npos) << r.err;
  }
  // The unchanged job still resumes.
  EXPECT_EQ(runCli(job(cut, "--resume"), "r_resume3").status, 0);
}

// Lines of a file so far (the job writes and flushes one whole line per record).
std::size_t linesIn(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

// The screw against itself on one thread: 15 face pairs, a few seconds, time to stop in between.
std::string screwStep() { return std::string(ZT_STEP_DIR) + "/screw.step"; }

TEST(BatchJob, StopWritesWhatIsDoneAndResumeFinishesTheJob) {
  batch::JobOptions o;
  o.modelA = screwStep();
  o.threads = 1;
  o.progress = batch::ProgressMode::None;
  std::ostringstream err;
  o.output = scratch("stop_whole.jsonl").string();
  const int wholeStatus = batch::runJob(o, err);
  ASSERT_TRUE(wholeStatus == 0 || wholeStatus == 2) << err.str();
  const auto whole = zt_test::recordsWithoutTiming(o.output);
  ASSERT_GE(whole.size(), 4u);

  // Stopped once the first record is out (header + 1 line).
  CancellationToken stop;
  o.stop = &stop;
  o.output = scratch("stop_cut.jsonl").string();
  std::filesystem::remove(o.output);
  std::thread stopper([&] {
    while (linesIn(o.output) < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stop.cancel();
  });
  const int status = batch::runJob(o, err);
  stopper.join();
  EXPECT_EQ(status, batch::kExitStopped) << err.str();
  EXPECT_NE(err.str().find("stopped"), std::string::npos) << err.str();
  nlohmann::json sum;
  const auto cut = batch::readRecords(o.output, &sum);
  ASSERT_TRUE(sum.is_object()) << "no summary after the stop";
  EXPECT_TRUE(sum["stopped"].get<bool>());
  EXPECT_GE(cut.size(), 1u);
  EXPECT_GE(sum["pairs_not_done"].get<std::size_t>(), 1u);
  EXPECT_EQ(cut.size() + sum["pairs_not_done"].get<std::size_t>(), sum["pairs"].get<std::size_t>());
  for (const auto& r : cut) EXPECT_EQ(r["error"].get<std::string>().find("cancelled"), std::string::npos) << r.dump();

  // --resume without a stop: the same records as the uninterrupted job, the done ones not redone.
  o.stop = nullptr;
  o.resume = true;
  EXPECT_EQ(batch::runJob(o, err), wholeStatus) << err.str();
  EXPECT_EQ(zt_test::recordsWithoutTiming(o.output), whole);
  batch::readRecords(o.output, &sum);
  EXPECT_EQ(sum["resumed_pairs"].get<std::size_t>(), cut.size());
  EXPECT_FALSE(sum["stopped"].get<bool>());

  // Stopped before it starts: no record, every pair not done, still a header and a summary.
  CancellationToken early;
  early.cancel();
  o.stop = &early;
  o.resume = false;
  o.output = scratch("stop_early.jsonl").string();
  EXPECT_EQ(batch::runJob(o, err), batch::kExitStopped);
  nlohmann::json header;
  EXPECT_TRUE(batch::readRecords(o.output, &sum, &header).empty());
  EXPECT_TRUE(header.is_object());
  EXPECT_EQ(sum["pairs_not_done"].get<std::size_t>(), sum["pairs"].get<std::size_t>());
}

TEST(BatchJob, SigtermStopsTheCommandCleanlyWithStatus143) {
  const auto whole = scratch("sig_whole.jsonl").string(), out = scratch("sig.jsonl").string();
  const std::string args = "batch " + screwStep() + " --threads 1 --progress none -o ";
  const int wholeStatus = runCli(args + whole, "sig_whole").status;
  std::filesystem::remove(out);
  // In the background; SIGTERM once its first record is written; the shell reports its status.
  const auto statusFile = scratch("sig.status").string();
  const std::string cmd = "( " + std::string(ZT_CLI_PATH) + " " + args + out + " 2>" + scratch("sig.stderr").string() +
                          " & pid=$!; n=0; while [ \"$(grep -c . " + out + " 2>/dev/null || echo 0)\" -lt 2 ] && [ $n -lt 30000 ]; do "
                          "sleep 0.001; n=$((n+1)); done; kill -TERM $pid; wait $pid; echo $? > " + statusFile + " )";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream sf(statusFile);
  int status = -1;
  sf >> status;
  EXPECT_EQ(status, 143);  // 128 + SIGTERM
  nlohmann::json sum;
  const auto cut = batch::readRecords(out, &sum);
  ASSERT_TRUE(sum.is_object());
  EXPECT_TRUE(sum["stopped"].get<bool>());
  EXPECT_EQ(cut.size() + sum["pairs_not_done"].get<std::size_t>(), sum["pairs"].get<std::size_t>());
  EXPECT_EQ(runCli(args + out + " --resume", "sig_resume").status, wholeStatus);
  EXPECT_EQ(zt_test::recordsWithoutTiming(out), zt_test::recordsWithoutTiming(whole));
}

// The box 2 x 1.5 x 1 against a copy shifted by 1 along x: four faces coincide with their copies
// over x in [1, 2] (areas 1, 1, 1.5, 1.5: 5 in all, exactly); every other pair meets in curves.
TEST(BatchJob, OverlapsOfCoincidentFacesAreKept) {
  const auto out = scratch("overlap.jsonl").string();
  const std::string shift = "1,0,0,1,0,1,0,0,0,0,1,0";
  ASSERT_EQ(runCli("batch " + zt_test::boxStep() + " --transform-b " + shift + " --progress none -o " + out, "overlap").status, 0);
  nlohmann::json sum;
  const auto recs = batch::readRecords(out, &sum);
  EXPECT_EQ(sum["overlaps"].get<int>(), 4);
  const model::Model a = model::Model::load(zt_test::boxStep());
  model::Model b = model::Model::load(zt_test::boxStep());
  b.transform(model::parseAffineMap(shift));
  // Each region is two outlines, one in each face's parameters (not matched vertex by vertex):
  // each must enclose the coincident area, measured in 3D on its own face.
  const auto polygonArea = [](const model::Model& m, int face, const std::vector<Point2>& poly) {
    std::vector<Vec3> pts;
    for (const Point2& q : poly) pts.push_back(m.evaluateFace(face, q[0], q[1]));
    return zonotrace::testing::planarPolygonArea(pts);
  };
  double area = 0, areaB = 0;
  for (const auto& rj : recs) {
    const batch::FacePairRecord r = batch::recordFromJson(rj);
    ASSERT_EQ(r.overlaps.size(), r.overlapSources.size());
    for (const OverlapRegion& o : r.overlaps) {
      ASSERT_GE(o.uvA.size(), 3u);
      ASSERT_GE(o.stB.size(), 3u);
      area += polygonArea(a, r.faceA, o.uvA);
      areaB += polygonArea(b, r.faceB, o.stB);
    }
  }
  EXPECT_NEAR(areaB, 5.0, 1e-9);
  EXPECT_NEAR(area, 5.0, 1e-9);
}

// A torus (R = 3, r = 1) cut by a bitangent plane through its centre (tilted by asin(r/R) about
// the y axis) is two Villarceau circles of radius R, centred at (0, ±r, 0), crossing where the
// plane touches the torus — on its seam (u = 0) and at u = π. The face pair must come out as the
// four arcs between those two points, each ending `branch` at both ends (also the ones on the
// seam, which is a trim edge of the face), 4πR long in all, every vertex on both surfaces.
TEST(BatchJob, TorusCutByABitangentPlaneIsFourArcsBetweenTwoBranchPoints) {
  const double R = 3, r = 1, th = std::asin(r / R);
  const auto torus = scratch("torus.step").string(), plane = scratch("bitangent.step").string();
  {
    STEPControl_Writer w;
    w.Transfer(BRepPrimAPI_MakeTorus(R, r).Shape(), STEPControl_AsIs);
    w.Write(torus.c_str());
  }
  const gp_Dir n(-std::sin(th), 0, std::cos(th));
  {
    STEPControl_Writer w;
    w.Transfer(BRepBuilderAPI_MakeFace(gp_Pln(gp_Ax3(gp_Pnt(0, 0, 0), n, gp_Dir(std::cos(th), 0, std::sin(th)))), -5, 5, -5, 5).Shape(),
               STEPControl_AsIs);
    w.Write(plane.c_str());
  }
  const auto out = scratch("torus.jsonl").string();
  ASSERT_EQ(runCli("batch " + torus + " " + plane + " --progress none -o " + out, "torus").status, 0);
  const auto recs = batch::readRecords(out);
  ASSERT_EQ(recs.size(), 1u);
  const batch::FacePairRecord rec = batch::recordFromJson(recs[0]);
  EXPECT_EQ(rec.status, "complete") << rec.error;
  ASSERT_EQ(rec.curves.size(), 4u);
  const double tol = 1e-6;
  double length = 0;
  for (const IntersectionCurve& c : rec.curves) {
    EXPECT_FALSE(c.closed);
    ASSERT_EQ(c.ends.size(), 2u);
    EXPECT_EQ(c.ends[0], "branch");
    EXPECT_EQ(c.ends[1], "branch");
    for (std::size_t k = 0; k < c.points.size(); ++k) {
      const Point3& p = c.points[k];
      const double onTorus = std::hypot(std::hypot(p[0], p[1]) - R, p[2]) - r;
      const double onPlane = n.X() * p[0] + n.Y() * p[1] + n.Z() * p[2];
      EXPECT_LT(std::fabs(onTorus), tol);
      EXPECT_LT(std::fabs(onPlane), tol);
      // On one of the two circles: |p − (0, ±r, 0)| = R.
      EXPECT_LT(std::min(std::fabs(std::hypot(p[0], p[1] - r, p[2]) - R), std::fabs(std::hypot(p[0], p[1] + r, p[2]) - R)), 2 * tol);
      if (k > 0) length += std::hypot(p[0] - c.points[k - 1][0], p[1] - c.points[k - 1][1], p[2] - c.points[k - 1][2]);
    }
  }
  // Chords are shorter than the arcs by at most what the chord tolerance allows (a few 1e-7 here).
  EXPECT_NEAR(length, 4 * M_PI * R, 1e-5);
}

TEST(BatchJob, ProgressJsonIsOneObjectPerLine) {
  const auto out = scratch("p.jsonl").string();
  const auto r = runCli("batch " + zt_test::boxStep() + " --engine occt --progress json -o " + out, "progress");
  ASSERT_EQ(r.status, 0) << r.err;
  std::stringstream ss(r.err);
  std::string line;
  int n = 0;
  nlohmann::json last;
  while (std::getline(ss, line)) {
    last = nlohmann::json::parse(line);
    ASSERT_TRUE(last.contains("progress"));
    ++n;
  }
  ASSERT_GT(n, 0);
  EXPECT_EQ(last["progress"]["done"], last["progress"]["total"]);
  // Nothing on a non-terminal by default.
  const auto quiet = runCli("batch " + zt_test::boxStep() + " --engine occt -o " + out, "progress2");
  EXPECT_EQ(quiet.status, 0);
  EXPECT_TRUE(quiet.err.empty()) << quiet.err;
}

// Limits per face pair, at the limit and past it: the certified engine on the box against the
// moved cylinder, with no limit, then with a time limit or a budget far too small.
TEST(BatchJob, EveryFacePairEndsWithinItsLimitsWithTheReason) {
  const auto run = [](const std::string& extra, const std::string& tag, nlohmann::json& sum) {
    const auto out = scratch(tag + ".jsonl").string();
    const auto r = runCli("batch " + zt_test::boxStep() + " " + zt_test::cylinderStep() +
                              " --progress none --transform-b " + kMove + " -o " + out + " " + extra,
                          tag);
    auto recs = batch::readRecords(out, &sum);
    return std::make_pair(r.status, recs);
  };
  nlohmann::json sum;
  const auto [free, freeRecs] = run("--pair-time-limit 0", "lim_none", sum);
  EXPECT_EQ(free, 0);
  EXPECT_EQ(sum["incomplete"], 0);
  EXPECT_TRUE(sum["unfinished_pairs"].empty());
  EXPECT_GT(sum["peak_rss_mb"].get<double>(), 0);
  std::size_t withCurves = 0;
  for (const auto& r : freeRecs) withCurves += !r["curves"].empty();
  ASSERT_GT(withCurves, 0u);
  // A time limit of 1 us: every face pair with work to do stops at it, says so, the job goes on.
  const auto [timed, timedRecs] = run("--pair-time-limit 0.000001", "lim_time", sum);
  EXPECT_EQ(timed, 2);
  EXPECT_EQ(timedRecs.size(), freeRecs.size());
  EXPECT_GT(sum["incomplete"].get<int>(), 0);
  EXPECT_EQ(sum["unfinished_pairs"].size(), sum["incomplete"].get<std::size_t>());
  for (const auto& u : sum["unfinished_pairs"])
    EXPECT_NE(u["reason"].get<std::string>().find("time limit"), std::string::npos) << u.dump();
  for (const auto& r : timedRecs) EXPECT_LT(r["seconds"].get<double>(), 1.0);
  // A budget of one work unit: the same, with the budget named.
  const auto [budget, budgetRecs] = run("--budget 1", "lim_budget", sum);
  EXPECT_EQ(budget, 2);
  EXPECT_GT(sum["incomplete"].get<int>(), 0);
  for (const auto& u : sum["unfinished_pairs"])
    EXPECT_NE(u["reason"].get<std::string>().find("budget"), std::string::npos) << u.dump();
}

// A face that cannot be converted (an offset surface has no exact rational Bézier form) is
// named, counted, listed in the summary, and makes the exit status 2 unless --allow-partial.
TEST(BatchJob, FacesNotConvertedAreReportedAndSetTheExitStatus) {
  const std::string path = scratch("offset_and_box.step").string();
  {
    TopoDS_Compound c;
    BRep_Builder b;
    b.MakeCompound(c);
    b.Add(c, BRepPrimAPI_MakeBox(2.0, 1.5, 1.0).Shape());
    Handle(Geom_OffsetSurface) off = new Geom_OffsetSurface(new Geom_Plane(gp_Pnt(0, 0, 0.5), gp_Dir(0, 0, 1)), 0.1);
    b.Add(c, BRepBuilderAPI_MakeFace(off, 0.0, 1.0, 0.0, 1.0, 1e-7).Face());
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));  // the writer's statistics
    STEPControl_Writer w;
    w.Transfer(c, STEPControl_AsIs);
    ASSERT_EQ(w.Write(path.c_str()), IFSelect_RetDone);
  }
  const auto out = scratch("offset.jsonl").string();
  const auto strict = runCli("batch " + path + " --engine occt --progress none -o " + out, "offset1");
  nlohmann::json sum;
  batch::readRecords(out, &sum);
  ASSERT_EQ(sum["face_errors_a"].size(), 1u) << sum.dump();
  EXPECT_EQ(sum["face_errors_a"][0]["surface"], "offset");
  EXPECT_EQ(strict.status, 2) << strict.err;
  EXPECT_NE(strict.err.find("1 of 7 faces not converted"), std::string::npos) << strict.err;
  const auto partial = runCli("batch " + path + " --engine occt --progress none --allow-partial -o " + out, "offset2");
  EXPECT_EQ(partial.status, 0) << partial.err;
  EXPECT_NE(partial.err.find("not converted"), std::string::npos) << partial.err;
}

// A STEP file with the second half of its DATA section removed (cut at an entity boundary, then
// properly terminated): it reads, but the shell's references to the removed faces dangle.
TEST(BatchJob, FacesLostFromACutStepFileAreCountedAndSetTheExitStatus) {
  std::ifstream in(screwStep(), std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), {});
  const std::size_t data = all.find("DATA;") + 5, end = all.find("ENDSEC;", data);
  ASSERT_NE(end, std::string::npos);
  std::size_t cut = data + (end - data) / 2;
  cut = all.rfind(";\n", cut) + 2;  // after a whole entity
  const auto half = scratch("screw_half.step").string();
  std::ofstream(half, std::ios::binary) << all.substr(0, cut) << "ENDSEC;\nEND-ISO-10303-21;\n";
  // The truth from the two files read on their own: the full model's faces minus those read.
  const std::size_t fullFaces = model::Model::load(screwStep()).faces().size();
  const model::Model halfModel = model::Model::load(half);
  ASSERT_LT(halfModel.faces().size(), fullFaces);
  EXPECT_EQ(halfModel.fileLosses().facesLost, fullFaces - halfModel.faces().size());
  EXPECT_GT(halfModel.fileLosses().entitiesFailed, 0u);
  EXPECT_EQ(model::Model::load(screwStep()).fileLosses().facesLost, 0u);
  EXPECT_EQ(model::Model::load(screwStep()).fileLosses().entitiesFailed, 0u);

  const auto out = scratch("half.jsonl").string();
  const auto r = runCli("batch " + half + " --progress none -o " + out, "half");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(std::to_string(fullFaces - halfModel.faces().size()) + " faces lost reading the file"), std::string::npos)
      << r.err;
  nlohmann::json sum;
  batch::readRecords(out, &sum);
  EXPECT_EQ(sum["faces_lost_in_file_a"].get<std::size_t>(), fullFaces - halfModel.faces().size());
  EXPECT_EQ(runCli("batch " + half + " --progress none --allow-partial -o " + out, "half2").status, 0);
}

TEST(BatchJob, BadFilesGetOneClearErrorLine) {
  std::ofstream(scratch("garbage.obj").string()) << "this is not a mesh\n";
  std::ofstream(scratch("notstep.step").string()) << "hello\n";
  for (const std::string& f : {scratch("missing.step").string(), scratch("notstep.step").string(),
                               scratch("garbage.obj").string(), std::string("/")}) {
    const auto r = runCli("batch " + f + " --engine occt -o " + scratch("bad.jsonl").string(), "bad");
    EXPECT_EQ(r.status, 1) << f;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << r.err;
  }
  EXPECT_EQ(runCli("batch " + zt_test::boxStep() + " --shard 3/3", "badshard").status, 1);
  EXPECT_EQ(runCli("batch " + zt_test::boxStep() + " --transform-b 1,2,3", "badtr").status, 1);
}

}  // namespace

namespace {

TEST(BatchJob, SceneOutputsHoldTheCurves) {
  for (const std::string ext : {"glb", "vtm"}) {
    const auto out = scratch("scene." + ext).string();
    std::filesystem::remove(out);
    const auto r = runCli(job(out), "scene_" + ext);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(out)) << out;
    EXPECT_FALSE(batch::readRecords(out + ".jsonl").empty());  // the records, resumable
  }
}

}  // namespace
