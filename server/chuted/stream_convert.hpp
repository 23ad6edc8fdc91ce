#pragma once
// Engine measurements to their stream messages.
#include "chute/depth_profile.hpp"
#include "chute/flow_state.hpp"
#include "chute/pile_summary.hpp"
#include "chute/v1/run.pb.h"
#include "chute/v1/stream.pb.h"

namespace chute::server {

void to_proto(const ProfileFrame& frame, v1::ProfileFrame* out);
void to_proto(const PileSummary& summary, v1::TraceSample* out);
v1::FlowState to_proto(FlowState state);

}  // namespace chute::server
