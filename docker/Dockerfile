# zonotrace-server container image.
#   docker build -f docker/Dockerfile -t zonotrace-server .
#   docker run --rm -p 50051:50051 zonotrace-server            # then: grpcurl -plaintext localhost:50051 list
#   docker run --rm --read-only --cap-drop ALL --security-opt no-new-privileges -p 50051:50051 zonotrace-server
# Runs as uid/gid 10001 and works on a read-only root file system: the server writes no file (only
# stdout/stderr), so it needs no writable volume. docker/check-readonly.sh checks both; Kubernetes:
# docker/k8s/zonotrace-server.yaml.
# Stage 1 builds only the server on Debian bookworm with the packages of scripts/setup (keep the two
# lists in step); stage 2 is bookworm-slim with just the shared libraries the binary links, found with
# ldd + dpkg -S in stage 1, so the runtime list cannot drift from the build.

FROM debian:bookworm AS build
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update -q && apt-get install -y -q --no-install-recommends \
      cmake ninja-build g++ pkg-config ca-certificates \
      nlohmann-json3-dev libcli11-dev \
      libtinygltf-dev libvtk9-dev libopenmesh-dev \
      libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# Tests, benchmarks and the batch job (OCCT, CGAL, OpenSubdiv) are not needed for the server.
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DZT_BUILD_TESTS=OFF -DZT_BUILD_BENCH=OFF -DZT_BUILD_BATCH=OFF -DZT_BUILD_SERVER=ON \
    && ninja -C /build zonotrace-server \
    && strip /build/zonotrace-server \
    && ldd /build/zonotrace-server | awk '/=> \// {print $3}' | xargs -r realpath \
       | xargs -r dpkg -S 2>/dev/null | cut -d: -f1 | sort -u > /build/runtime-packages.txt \
    && cat /build/runtime-packages.txt

FROM debian:bookworm-slim AS runtime
ARG DEBIAN_FRONTEND=noninteractive
COPY --from=build /build/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update -q \
    && apt-get install -y -q --no-install-recommends $(cat /tmp/runtime-packages.txt) \
    && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
    && groupadd --system --gid 10001 zonotrace \
    && useradd --system --uid 10001 --gid 10001 --no-create-home --home-dir /nonexistent \
       --shell /usr/sbin/nologin zonotrace
COPY --from=build /build/zonotrace-server /usr/local/bin/zonotrace-server
# Numeric, so that Kubernetes' runAsNonRoot can verify it without a runAsUser.
USER 10001:10001
EXPOSE 50051
# A real gRPC health check (grpc.health.v1.Health/Check of zonotrace.v1.Intersector), by the server
# binary itself in client mode: exit 0 only when SERVING. No grpcurl/Go in the image.
HEALTHCHECK --interval=30s --timeout=5s --start-period=5s --retries=3 \
  CMD ["/usr/local/bin/zonotrace-server", "--health-check", "127.0.0.1:50051"]
ENTRYPOINT ["/usr/local/bin/zonotrace-server", "--listen", "0.0.0.0:50051"]
CMD ["--threads", "2"]
