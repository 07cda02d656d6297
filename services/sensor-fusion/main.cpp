// sensor-fusion: camera frame + sonar reading -> task parameters (FL, LS, WS, AS, bundling point).
#include <opencv2/core/utility.hpp>

#include "datethin/dds/service_main.hpp"
#include "fusion_node.hpp"

int main(int argc, char** argv) {
  return datethin::dds::service_main(
      argc, argv,
      {.name = "sensor-fusion",
       .description =
           "CameraFrame + SonarReading in, TaskParameters out (perception: docs/vision.md)",
       .schema = datethin::fusion::config_schema(),
       .add_options = {},
       .offline = {},
       .partitioned = true,
       .run = [](datethin::dds::ServiceNode& node, const datethin::runtime::Config& config) {
         // Perception runs on the node's one thread: OpenCV's thread pool would only contend with
         // the recorder and the other services for the two cores (and spin between frames); more
         // throughput comes from more instances (--scale), each owning a share of the tasks.
         cv::setNumThreads(1);
         datethin::fusion::FusionNode fusion(node, config);
         return node.run();
       }});
}
