#include "chuted/stream_convert.hpp"

namespace chute::server {

namespace {

void copy(const std::vector<double>& from, google::protobuf::RepeatedField<double>* to) {
  to->Assign(from.begin(), from.end());
}

void copy_stress(const std::vector<double> (&from)[kStressComponents], v1::StressProfile* to) {
  copy(from[kXX], to->mutable_xx());
  copy(from[kYY], to->mutable_yy());
  copy(from[kZZ], to->mutable_zz());
  copy(from[kXY], to->mutable_xy());
  copy(from[kXZ], to->mutable_xz());
  copy(from[kYZ], to->mutable_yz());
}

}  // namespace

void to_proto(const ProfileFrame& f, v1::ProfileFrame* out) {
  out->set_start_step(f.start_step);
  out->set_end_step(f.end_step);
  out->set_start_time(f.start_time);
  out->set_end_time(f.end_time);
  out->set_samples(f.samples);
  copy(f.z, out->mutable_z());
  copy(f.particle_count, out->mutable_particle_count());
  copy(f.volume_fraction, out->mutable_volume_fraction());
  copy(f.velocity_x, out->mutable_velocity_x());
  copy(f.velocity_y, out->mutable_velocity_y());
  copy(f.velocity_z, out->mutable_velocity_z());
  copy(f.spin_x, out->mutable_spin_x());
  copy(f.spin_y, out->mutable_spin_y());
  copy(f.spin_z, out->mutable_spin_z());
  copy(f.temperature_x, out->mutable_temperature_x());
  copy(f.temperature_y, out->mutable_temperature_y());
  copy(f.temperature_z, out->mutable_temperature_z());
  copy(f.temperature, out->mutable_temperature());
  copy(f.strain_rate, out->mutable_strain_rate());
  copy_stress(f.stress_kinetic, out->mutable_stress_kinetic());
  copy_stress(f.stress_contact, out->mutable_stress_contact());
}

void to_proto(const PileSummary& s, v1::TraceSample* out) {
  out->set_mobile_count(s.mobile_count);
  out->set_kinetic_energy_per_particle(s.kinetic_energy_per_particle);
  out->set_translational_energy_per_particle(s.translational_energy_per_particle);
  out->set_rotational_energy_per_particle(s.rotational_energy_per_particle);
  out->set_potential_energy_per_particle(s.potential_energy_per_particle);
  out->set_elastic_energy_per_particle(s.elastic_energy_per_particle);
  out->set_mean_velocity_x(s.mean_velocity_x);
  out->set_base_surface(s.base_surface);
  out->set_height(s.height);
  out->set_contact_count(s.contact_count);
  out->set_max_overlap_ratio(s.max_overlap_ratio);
}

v1::FlowState to_proto(FlowState state) {
  switch (state) {
    case FlowState::at_rest:
      return v1::FLOW_STATE_AT_REST;
    case FlowState::steady:
      return v1::FLOW_STATE_STEADY;
    case FlowState::accelerating:
      return v1::FLOW_STATE_ACCELERATING;
    case FlowState::decelerating:
      return v1::FLOW_STATE_DECELERATING;
    case FlowState::avalanching:
      return v1::FLOW_STATE_AVALANCHING;
    case FlowState::irregular:
      return v1::FLOW_STATE_IRREGULAR;
  }
  return v1::FLOW_STATE_UNSPECIFIED;
}

}  // namespace chute::server
