# milepost image: the same package list as a developer machine (docker/install-deps.sh).
#   docker build -f docker/Dockerfile -t milepost .
#   docker compose -f docker/compose.yaml up
FROM debian:12

COPY docker/install-deps.sh /opt/milepost/docker/install-deps.sh
RUN apt-get update \
 && bash /opt/milepost/docker/install-deps.sh \
 && rm -rf /var/lib/apt/lists/*

COPY . /opt/milepost
WORKDIR /opt/milepost
RUN cmake --preset default && cmake --build --preset default

ENV PATH=/opt/milepost/build/bin:$PATH \
    MILEPOST_DDS_PROFILE=/opt/milepost/docker/fastdds_profile.xml
CMD ["milepost-launch", "launch_configs/demo.yaml"]
