#pragma once
// Truth and estimates from MCAP recordings (milepost-record or milepost-sim files): the channel's
// schema name (or, for a schemaless channel, its dds_type metadata, then the topic contract) tells
// the type; payloads are CDR.
#include <string>
#include <vector>

#include "milepost/evaluation/clip_metrics.hpp"

namespace milepost::evaluation {

// Every GroundTruth message of `topic`. Throws InputError naming the file and the problem.
std::vector<TruthSample> read_truth(const std::string& path, const std::string& topic);

struct EstimateStream {
  EstimateType type = EstimateType::LocalizationOutput;
  std::vector<EstimateSample> samples;
};

// Every message of `topic`, which must carry a LidarPose, Pva or LocalizationOutput.
EstimateStream read_estimates(const std::string& path, const std::string& topic);

}  // namespace milepost::evaluation
