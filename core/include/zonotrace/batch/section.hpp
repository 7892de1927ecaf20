#pragma once
// The section of a batch job as a CAD user wants it: the per-face-pair curves joined across faces
// into wires (as BRepAlgoAPI_Section gives a connected set of edges), and written as B-spline
// edges through OpenCASCADE (.step / .brep).
//
// Joining rule. Every open curve has two ends. Two ends are the same point of the section when
//     |p - q| <= r_p + r_q,   r = 2.5 tol + 2 e,
// where e is the largest edge tolerance (BRep_Tool::Tolerance) of the face whose trim or
// boundary the end lies on (its label "a:..." or "b:..."; 0 for ends labelled otherwise, and for
// subdivision faces). Why that is sound: a curve leaves a face where it leaves the face's trim
// band, so its end lies within 1.1 tol (the band, tol, plus the bisection's 0.1 tol) of the trim's
// image on the surface, and that image lies within e of the model's edge (its tolerance says so).
// The piece in the neighbouring face pair ends within the same distance of the same edge, on the
// same intersection curve, so where the curve crosses the edge at an angle of 30 degrees or more
// the two ends are at most 2 (1.1 tol + e) / sin 30 = 4.4 tol + 4 e apart, which the rule accepts
// (5 tol + 2 (e_p + e_q)). Crossings at smaller angles can leave a larger gap, and so, measured,
// can others: generated parts against moved copies have neighbouring ends 8-15 tol apart, also at
// 40-70 degrees (why is not established; pcurves farther from their edges than the stated
// tolerance would do it). Hence a second rule, for ends the first leaves alone: an end on a trim
// (a:... / b:...) and the nearest other such end of another curve are joined when each is the
// other's nearest and |p - q| <= r_p + r_q + 100 tol. A section curve cannot end on the trim of a
// face of a closed solid (it goes on in the neighbouring face), so such an end has a partner;
// being mutual nearest keeps the pairing unambiguous, and 100 tol takes crossings down to about
// 1.5 degrees. (On open shells and in one-model checks a curve can end on a trim; two such ends
// within 100 tol of each other are then joined too: at 1e-6 in millimetres, 0.1 micrometre.)
// Ends left free after both rules stay free ends (counted; the nearest within kGapFactor x the
// first rule's distance listed as a gap), never joined to a wrong partner by a wider radius.
// Ends are grouped by single linkage over a uniform grid (cell = the largest 2 r), so the join is
// O(n) for n ends, not O(n^2). A group of exactly two ends is a join; a group of one end is a free
// end of a wire; a group of three or more is a junction (a branch point, or a model vertex where
// several face pairs' curves meet): the wires end there, none is joined through it arbitrarily.
// A curve whose both ends fall in one group is a closed wire when the group has no other ends; a
// short curve inside a group with others (no longer than twice its ends' join distances: a sliver
// of a face corner) is taken into the wire passing through when the group otherwise joins two
// ends, and is a wire of its own otherwise; a longer one (a loop through a branch point) counts
// twice at its group, which is then a junction, and is a wire from that junction back to it.
// Curves the engine closed are closed wires of one piece.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "zonotrace/batch/batch.hpp"

namespace zonotrace::batch {

struct WirePiece {
  std::size_t record = 0;  ///< index into the records
  std::size_t curve = 0;   ///< index into that record's curves
  bool reversed = false;   ///< walked from its last vertex to its first
  /// Nodes (into Section::nodes) at the curve's first and last vertex; -1 for a curve the engine closed.
  long nodeFirst = -1, nodeLast = -1;
};

struct SectionNode {
  Point3 point{};            ///< the mean of the ends grouped there
  std::size_t ends = 0;      ///< curve ends grouped there
  std::size_t degree = 0;    ///< of those, the ends of curves that are not slivers (1: a free end, 2: a join, >= 3: a junction)
  double spread = 0;         ///< largest distance of one of those ends from `point`
  bool loose = false;        ///< joined by the second rule (two ends on trims, mutual nearest)
};

struct SectionWire {
  std::vector<WirePiece> pieces;  ///< in order along the wire, each end to end with the next
  bool closed = false;
  /// Nodes (into Section::nodes) at the first and last piece's outer ends; -1 when closed.
  long start = -1, end = -1;
};

/// Two free ends nearer each other than kGapFactor times their join distance (but not joined):
/// most likely one point of the section that two face pairs cut at a grazing angle, shown so a
/// user can look (the wires stay apart).
struct SectionGap {
  long a = -1, b = -1;  ///< nodes (free ends), a < b
  double distance = 0;
};
inline constexpr double kGapFactor = 100;
/// The second rule's slack, in units of the tolerance (see the header).
inline constexpr double kLooseJoin = 100;

struct Section {
  std::vector<SectionWire> wires;
  std::vector<SectionNode> nodes;  ///< every group of ends (joins, free ends, junctions)
  std::size_t joins = 0, freeEnds = 0, junctions = 0;
  std::size_t looseJoins = 0;      ///< of the joins, those made by the second rule
  std::vector<SectionGap> gaps;    ///< each free end with its nearest such free end, once per pair
};

struct JoinOptions {
  double tolerance = kDefaultTolerance;
  /// Per face of model A (B): the largest edge tolerance of the face (faceEdgeTolerances); empty: 0.
  std::vector<double> edgeToleranceA, edgeToleranceB;
};

/// Joins the records' curves into wires by the rule above. Curves with fewer than 2 points are
/// left out. Deterministic: the same records give the same wires in the same order.
Section joinCurves(const std::vector<FacePairRecord>& records, const JoinOptions& options);

/// The wire's vertices end to end (shared ends of consecutive pieces once; closed: first not repeated).
std::vector<Point3> wirePoints(const Section& s, std::size_t wire, const std::vector<FacePairRecord>& records);

/// For the summary record: wire count, closed wires, junctions, free ends and, per wire, its
/// pieces (face pair, curve index in that pair's record, reversed), face-pair list, length and end points.
nlohmann::json toJson(const Section& s, const std::vector<FacePairRecord>& records, const JoinOptions& options);

/// The largest BRep_Tool::Tolerance of each face's edges (STEP models; zeros for subdivision).
std::vector<double> faceEdgeTolerances(const model::Model& m);

// ---- export ---------------------------------------------------------------------------------
struct ExportStats {
  std::size_t edges = 0, wires = 0;
  std::size_t cubicEdges = 0;   ///< interpolating cubic B-splines that passed the deviation check
  std::size_t linearEdges = 0;  ///< degree-1 B-splines (the polyline), where the cubic did not pass
  std::size_t pcurves = 0;      ///< pcurves attached (at most two per edge)
  double maxDeviation = 0;      ///< largest measured |C(t) - S(p(t))| over edges and their faces
  double seconds = 0;
};

/// Writes the section's wires as OCCT edges, one edge per piece (consecutive edges share the vertex
/// at their node), to `path` (.step / .stp: STEPControl_Writer; .brep: BRepTools::Write), as a
/// compound of wires.
/// Fit, per piece: vertices closer than 1e-3 tol to the previous one dropped, chord-length
/// parameters t_k over all vertices; the 3D curve is the cubic C2 B-spline interpolating every m-th
/// vertex (and the last) at its t_k (GeomAPI_Interpolate), the pcurves on face A and face B the
/// cubics interpolating the records' (u,v) and (s,t) of the same vertices at the same t_k
/// (Geom2dAPI_Interpolate; on a periodic face unwrapped across the seam). m is the largest power of
/// two (at least 4 vertices kept) whose fit passes the check, sampled at every vertex of the piece
/// and between vertices (1 point for m > 1, 7 for m = 1): within `tolerance` of each vertex, within
/// max(`tolerance`, D) of both faces' surfaces (|C(t) - S(p(t))|, each face; D = the records' own
/// largest |P_k - S(uv_k)| on the piece, a fit is not asked to beat its input: a trim crossing is
/// a lerp of the chord in 3D and in (u,v), up to a few tol off a curved face) and within
/// 2 `tolerance` of the polyline's chord there (the chords are within `tolerance` of the true
/// curve: intersect.hpp (2)). When no m passes, the piece is written as degree-1 B-splines through all its
/// vertices (the polyline itself). The edge's tolerance is the largest |C(t) - S(p(t))| measured, at
/// least `tolerance` (so a degree-1 edge whose chords leave the surfaces by more says so).
/// Pcurves are attached where the face is a STEP face (for B: its OCCT face moved by `transformB`,
/// which must be rigid, else B's pcurves are left out). STEP keeps the 3D curves only: OCCT writes a
/// compound of wires without faces as a curve set, read back as the edges in order, without the
/// wires and pcurves; BREP keeps wires, shared vertices, pcurves and their surfaces.
/// Throws std::runtime_error with the reason (unknown extension, unwritable path, OCCT failure).
ExportStats writeSection(const model::Model& a, const model::Model* b, const std::optional<model::AffineMap>& transformB,
                         const std::vector<FacePairRecord>& records, const Section& section, double tolerance,
                         const std::string& path);

/// True when `path` ends in .step, .stp or .brep (any case): the section formats writeSection takes.
bool isSectionPath(const std::string& path);

}  // namespace zonotrace::batch
