#include "catenary/model/tension.h"

namespace catenary::model {

double payload_kg(const HoistParameters& h, Load load) {
  return load == Load::kFull ? h.payload_mass_kg : 0.0;
}

}  // namespace catenary::model
