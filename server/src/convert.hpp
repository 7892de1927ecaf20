#pragma once
// Request validation and conversion between zonotrace.v1 messages and the core types.
// Holds no geometry: it checks shapes and limits, then lets BezierPatch validate the numbers.
#include <cstdint>
#include <string>
#include <vector>

#include <grpcpp/support/status.h>

#include "zonotrace/v1/intersector.pb.h"
#include "zonotrace/io/write.hpp"
#include "zonotrace/patch/bezier_patch.hpp"
#include "zonotrace/result/intersection_result.hpp"

namespace zonotrace::server {

/// Server limits and defaults (from the command line).
struct Limits {
  int maxDegree = kMaxDegree;
  std::uint64_t defaultWorkBudget = 4'000'000;
  std::uint64_t maxWorkBudget = 64'000'000;
  double defaultTolerance = 1e-6;
  std::uint64_t maxMessageBytes = 64ull << 20;
  /// request_id: at most this many bytes, printable ASCII without spaces (it goes into logs and
  /// responses verbatim).
  std::size_t maxRequestIdBytes = 128;
  /// Largest response message: above it the answer is a clean `incomplete` result without curves
  /// or files, its reason naming the cap (under gRPC's 4 MiB default client receive limit).
  std::uint64_t maxResponseBytes = 3ull << 20;
};

/// `text` made safe for one log line: bytes outside printable ASCII (and '"', '\\', and spaces
/// when `escapeSpaces`, for unquoted fields) escaped as \xNN, cut after `maxBytes` input bytes
/// with the total length noted.
std::string logSafe(const std::string& text, std::size_t maxBytes, bool escapeSpaces = false);

/// A request the server refuses: the status code, the field path ("a.points") and why.
struct RequestError {
  grpc::StatusCode code = grpc::StatusCode::INVALID_ARGUMENT;
  std::string field;
  std::string message;  ///< full message, starting with the field path
};

/// A request that passed validation.
struct ValidatedRequest {
  BezierPatch a, b;
  double tolerance = 1e-6;
  std::uint64_t workBudget = 0;
  std::vector<v1::OutputFormat> formats;  ///< de-duplicated, request order
  bool withSurfaces = false;
  bool withParameterPlanes = false;
  bool splines = false;
  int splineSamples = 16;
};

/// Validates shapes, limits and numbers. Throws RequestError (INVALID_ARGUMENT naming the field,
/// RESOURCE_EXHAUSTED for over-limit degree or budget).
ValidatedRequest validateRequest(const v1::IntersectRequest& request, const Limits& limits);

/// The core patch as a message (flat points, u index outer).
void patchToProto(const BezierPatch& patch, v1::Patch* out);
/// The core result as a message.
void resultToProto(const IntersectionResult& result, v1::Result* out);

/// The io writer for a wire format; false for formats the server does not write.
bool ioFormat(v1::OutputFormat format, io::OutputFormat* out);
/// The formats this server can write (for GetInfo and validation).
std::vector<v1::OutputFormat> supportedFormats();

/// A gRPC status for `error`, with a google.rpc.BadRequest naming the field in the details.
grpc::Status toStatus(const RequestError& error);

}  // namespace zonotrace::server
