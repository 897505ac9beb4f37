#pragma once
// Reading [design] into a DesignSpec (model/design_spec.hpp): each constraint on by default,
// switchable, with its limit. Reading checks values and names file:line:col; catalogue ids are
// checked when the problem is built against a catalogue (src/bnb/problem.hpp).

#include "../core/error.hpp"
#include "../core/toml_reader.hpp"
#include "../model/design_spec.hpp"
#include "../model/parameters.hpp"

namespace heliodrone {

// Reads [design] (and its sub-tables). `limits` holds the constraint defaults as [limits] set
// them; `propulsion` is [physics] propulsion (the avionics default depends on it). Throws
// HeliodroneError naming file:line:col on bad input.
DesignSpec read_design_section(const TomlTable& table, const ConstraintLimits& limits,
                               PropulsionKind propulsion = PropulsionKind::kMomentum);

// The parameters of a [design] with the formulation's [physics] and [prices].
DesignParameters design_parameters(const DesignSpec& spec, const PhysicsConstants& physics, const PriceRules& prices);

}  // namespace heliodrone
