# The runtime image: the programs already built on this machine (build/bin) and only the Debian
# runtime libraries they link, on the local Debian 12 base (deploy/base-image.sh). Made by
# deploy/runtime-image.sh, which stages the build context and lists the packages (from ldd and
# dpkg -S on the built programs); the source-building image is deploy/Dockerfile.
FROM localhost/debian:bookworm
ARG RUNTIME_PACKAGES
RUN test -n "$RUNTIME_PACKAGES" \
 && apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $RUNTIME_PACKAGES \
 && rm -rf /var/lib/apt/lists/*
# The typical trajectories at the path compiled into tdmp-planner (staged under that full path).
COPY motion-data/ /
COPY deploy/ /opt/datethin/deploy/
COPY bin/ /opt/datethin/bin/
ENV PATH=/opt/datethin/bin:$PATH
