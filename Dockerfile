# The Atelier worker image, for render farms (docs/farm.md) and CI (docs/ci.md): the `atelier`
# binary, the project it renders with (nodes/, shaders/, groups/, graphs/, assets/, scripts/ in
# /project), lavapipe (Mesa's Vulkan CPU driver) for nodes without a GPU, and the Vulkan loader,
# which finds the driver that the NVIDIA container toolkit mounts on GPU nodes.
#
# Build from a checkout of the Atelier version you pin, and tag the image with that version:
#   git checkout v0.1.0 && docker build -t registry.example.com/atelier:v0.1.0 .
# The build stage and the runtime stage share a Debian release, so Mesa (22.3.6 on Debian 12)
# is the same as in the CI examples of docs/ci.md: references approved there stay comparable.

ARG RUST_IMAGE=rust:1.95-bookworm
ARG RUNTIME_IMAGE=debian:bookworm-slim

FROM ${RUST_IMAGE} AS build
WORKDIR /src
COPY . .
# --locked: the dependency versions of Cargo.lock, as the tests ran them.
RUN cargo build --release --locked --bin atelier

FROM ${RUNTIME_IMAGE}
# mesa-vulkan-drivers: lavapipe; libvulkan1: the loader (CPU and GPU nodes alike);
# libstdc++6: the one shared library the binary links besides libc.
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        mesa-vulkan-drivers libvulkan1 libstdc++6 \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/target/release/atelier /usr/local/bin/atelier
COPY nodes /project/nodes
COPY shaders /project/shaders
COPY graphs /project/graphs
COPY groups /project/groups
COPY assets /project/assets
COPY scripts /project/scripts
# GPU nodes: ask the NVIDIA container toolkit for the graphics (Vulkan) driver, not only CUDA.
ENV NVIDIA_DRIVER_CAPABILITIES=graphics,utility \
    ATELIER=/usr/local/bin/atelier
WORKDIR /project
CMD ["atelier", "--help"]
