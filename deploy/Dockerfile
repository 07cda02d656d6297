# One image for every service of the stack; deploy/docker-compose.yml picks the program.
# Built FROM a local Debian 12 base (no registry is reachable here): deploy/base-image.sh makes it;
# docs/deployment.md. deploy/runtime-image.sh makes a smaller image from programs already built.
FROM localhost/debian:bookworm
COPY deploy/install-deps.sh /tmp/install-deps.sh
RUN bash /tmp/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDATETHIN_BUILD_TESTS=OFF -DDATETHIN_BUILD_BENCH=OFF \
 && cmake --build /build -j"$(nproc)" \
 && mkdir -p /opt/datethin/deploy && cp -r /build/bin /opt/datethin/bin && cp /src/deploy/*.xml /opt/datethin/deploy/ \
 && rm -rf /build
ENV PATH=/opt/datethin/bin:$PATH
