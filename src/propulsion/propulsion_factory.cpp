#include "propulsion/propulsion_factory.hpp"

#include <fmt/format.h>

#include "propulsion/data_propulsion.hpp"
#include "propulsion/motor_propulsion.hpp"

namespace heliodrone {

const char* to_string(PropulsionKind kind) {
  switch (kind) {
    case PropulsionKind::kMomentum:
      return "momentum";
    case PropulsionKind::kData:
      return "data";
    case PropulsionKind::kMotor:
      return "motor";
  }
  return "unknown";
}

Expected<std::unique_ptr<PropulsionModel>> make_propulsion(const PropulsionRequest& r,
                                                           const PhysicsConstants& constants) {
  auto fail = [](std::string message) { return Error{ErrorCode::kInvalidInput, std::move(message), {}}; };
  if (!(r.battery_voltage_v > 0)) return fail("propulsion needs a positive battery voltage");
  std::optional<double> max_thrust = r.max_thrust_n;
  if (!max_thrust && r.combination && r.combination->max_thrust_g > 0) {
    max_thrust = r.combination->max_thrust_g * constants.gravity_m_s2 / 1000.0;
  }
  switch (r.kind) {
    case PropulsionKind::kMomentum: {
      if (!(r.diameter_m > 0 && r.pitch_m > 0)) return fail("momentum propulsion needs a propeller diameter and pitch");
      std::unique_ptr<PropulsionModel> m =
          std::make_unique<MomentumPropulsion>(r.diameter_m, r.pitch_m, r.battery_voltage_v, constants, max_thrust);
      return m;
    }
    case PropulsionKind::kData: {
      if (!r.combination) return fail("data propulsion needs a catalogue combination");
      std::optional<PropellerGeometry> geometry;
      if (r.diameter_m > 0 && r.pitch_m > 0) geometry = PropellerGeometry{r.diameter_m, r.pitch_m};
      auto d = DataPropulsion::from_combination(*r.combination, r.battery_voltage_v, constants, geometry);
      if (!d) return d.error();
      if (r.fit && r.motor && r.propeller) {
        auto m = r.fit->model_for(*r.motor, *r.propeller);
        if (!m) return m.error();
        d->set_outside_model(*m);
      }
      std::unique_ptr<PropulsionModel> m = std::make_unique<DataPropulsion>(std::move(*d));
      return m;
    }
    case PropulsionKind::kMotor: {
      if (!r.fit || !r.motor || !r.propeller)
        return fail("motor propulsion needs a fitted motor model, a motor and a propeller");
      auto m = r.fit->model_for(*r.motor, *r.propeller);
      if (!m) return m.error();
      std::unique_ptr<PropulsionModel> p =
          std::make_unique<MotorPropulsion>(*m, r.battery_voltage_v, r.air_density_kg_m3);
      return p;
    }
  }
  return fail("unknown propulsion model");
}

}  // namespace heliodrone
