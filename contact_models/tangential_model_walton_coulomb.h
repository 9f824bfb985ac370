/* ----------------------------------------------------------------------
   Tangential contact law "walton_coulomb": incremental elastic–sliding
   Coulomb law with cohesion, companion of normal model walton.
   Reference: ../shared/reference/contact_laws.md section 4.
   GPL-2.0-or-later, like LIGGGHTS.

   History: F_s (3 components, the tangential force on grain i).
   Each step:
     1. F_s is rotated into the current contact plane (projected, then
        rescaled to its former magnitude),
     2. F_s += -k_s(state) V_s dt, V_s the tangential relative velocity at
        the contact point (sidata.vtr*),
     3. |F_s| <= F_max = F_n tan(phi) + F_s^coh, F_s^coh = -F_n^adh tan(phi),
        i.e. F_max = tan(phi) (F_n - F_n^adh) >= 0; a trial force above
        F_max is scaled back onto it (sliding).

   | normal state (walton) | k_s used                   | F_max (state4Tangential 0: net_normal) | 1: bonded              |
   |-----------------------|----------------------------|----------------------------------------|------------------------|
   | 1 loading             | k_s                        | tan phi (F_n - F_n^adh)                | idem                   |
   | 2 un/reloading        | k_s k2/k1 = k_s / e_n^2    | idem                                   | idem                   |
   | 3 non-adhesive        | 0 (F_n = 0, so F_s = 0)    | 0                                      | 0                      |
   | 3 adhesive (F_n < 0)  | k_s / e_n^2 (*)            | tan phi (F_n - F_n^adh)                | -F_n^adh tan phi (higher) |
   | 4 adhesive            | k_s / e_n^2 (*)            | 0: F_n = F_n^adh = -k3 delta, no F_s   | -F_n^adh tan phi = k3 delta tan phi |

   (*) k_s with the normal model's adhesiveTangentialStiffness 1 (k1).
   bonded: F_max = tan(phi) max(F_n, 0) + F_s^coh, the bonded spring kept
   in state 4, held by the cohesion alone; the same arithmetic as the
   default wherever F_n >= 0.  Decision 0029.

   k_s(state) and F_n^adh come from the normal model in sidata.kt and
   sidata.Ft; this model therefore requires "model walton".
------------------------------------------------------------------------- */

#ifdef TANGENTIAL_MODEL
TANGENTIAL_MODEL(TANGENTIAL_WALTON_COULOMB,walton_coulomb,40)
#else
#ifndef TANGENTIAL_MODEL_WALTON_COULOMB_H_
#define TANGENTIAL_MODEL_WALTON_COULOMB_H_

#include "contact_models.h"
#include "tangential_model_base.h"
#include "walton_properties.h"
#include <cmath>
#include "update.h"
#include "error.h"
#include "global_properties.h"

namespace LIGGGHTS {
namespace ContactModels {

  template<>
  class TangentialModel<TANGENTIAL_WALTON_COULOMB> : public TangentialModelBase
  {
  public:
    TangentialModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase * c) :
      TangentialModelBase(lmp, hsetup, c),
      coeffFrict_(NULL), bonded_(false)
    {
      history_offset_ = hsetup->add_history_value("walton_fsx", "1");
      hsetup->add_history_value("walton_fsy", "1");
      hsetup->add_history_value("walton_fsz", "1");
    }

    inline void registerSettings(Settings &) {}

    inline void postSettings(IContactHistorySetup *, ContactModelBase * cmb)
    {
      if (cmb->get_history_offset("walton_delta_c") < 0)
        error->all(FLERR, "tangential walton_coulomb requires normal model walton "
                          "(pair_style gran model walton tangential walton_coulomb)");
    }

    inline void connectToProperties(PropertyRegistry & registry)
    {
      WaltonProperties::connect_friction(registry, "tangential walton_coulomb", coeffFrict_);
      bonded_ = WaltonProperties::choice(lmp, "state4Tangential", "tangential walton_coulomb",
                                         "net_normal", "bonded") == 1;
    }

    inline void surfacesIntersect(const SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
      const double enx = sidata.en[0];
      const double eny = sidata.en[1];
      const double enz = sidata.en[2];

      if (sidata.contact_flags) *sidata.contact_flags |= CONTACT_TANGENTIAL_MODEL;
      double * const fs = &sidata.contact_history[history_offset_];

      double F1 = fs[0], F2 = fs[1], F3 = fs[2];
      // 1. rotate into the contact plane, keeping the magnitude
      const double fdotn = F1 * enx + F2 * eny + F3 * enz;
      if (fdotn != 0.0) {
        const double mag2_old = F1 * F1 + F2 * F2 + F3 * F3;
        F1 -= fdotn * enx; F2 -= fdotn * eny; F3 -= fdotn * enz;
        const double mag2_new = F1 * F1 + F2 * F2 + F3 * F3;
        if (mag2_new > 0.0) {
          const double s = sqrt(mag2_old / mag2_new);
          F1 *= s; F2 *= s; F3 *= s;
        }
      }
      // 2. elastic increment with the state-dependent stiffness; not in a
      //    run's set-up pass (shearupdate false), which must give the force of
      //    the step before, as LIGGGHTS' own history model does: a deck that
      //    runs in chunks or resumes from a restart then equals one long run
      if (sidata.shearupdate) {
        const double kdt = sidata.kt * update->dt;
        F1 -= kdt * sidata.vtr1;
        F2 -= kdt * sidata.vtr2;
        F3 -= kdt * sidata.vtr3;
      }
      // 3. Coulomb limit with cohesion; state4Tangential 1 (bonded): an
      //    attractive F_n counts as 0, the cohesion F_s^coh alone remains
      const double Fn_lim = (bonded_ && sidata.Fn < 0.0) ? 0.0 : sidata.Fn;
      double Fmax = coeffFrict_[sidata.itype][sidata.jtype] * (Fn_lim - sidata.Ft);
      if (Fmax < 0.0) Fmax = 0.0;
      const double mag2 = F1 * F1 + F2 * F2 + F3 * F3;
      if (mag2 > Fmax * Fmax) {
        const double s = Fmax > 0.0 ? Fmax / sqrt(mag2) : 0.0;
        F1 *= s; F2 *= s; F3 *= s;
      }

      if (sidata.computeflag && sidata.shearupdate) {
        fs[0] = F1; fs[1] = F2; fs[2] = F3;
      }

      const double tor1 = eny * F3 - enz * F2;
      const double tor2 = enz * F1 - enx * F3;
      const double tor3 = enx * F2 - eny * F1;

      if (sidata.is_wall) {
        const double ar = sidata.area_ratio;
        i_forces.delta_F[0] += F1 * ar;
        i_forces.delta_F[1] += F2 * ar;
        i_forces.delta_F[2] += F3 * ar;
        i_forces.delta_torque[0] += -sidata.cri * tor1 * ar;
        i_forces.delta_torque[1] += -sidata.cri * tor2 * ar;
        i_forces.delta_torque[2] += -sidata.cri * tor3 * ar;
      } else {
        i_forces.delta_F[0] += F1;
        i_forces.delta_F[1] += F2;
        i_forces.delta_F[2] += F3;
        j_forces.delta_F[0] -= F1;
        j_forces.delta_F[1] -= F2;
        j_forces.delta_F[2] -= F3;
        i_forces.delta_torque[0] += -sidata.cri * tor1;
        i_forces.delta_torque[1] += -sidata.cri * tor2;
        i_forces.delta_torque[2] += -sidata.cri * tor3;
        j_forces.delta_torque[0] += -sidata.crj * tor1;
        j_forces.delta_torque[1] += -sidata.crj * tor2;
        j_forces.delta_torque[2] += -sidata.crj * tor3;
      }
    }

    inline void surfacesClose(SurfacesCloseData & scdata, ForceData &, ForceData &)
    {
      if (scdata.contact_flags) *scdata.contact_flags &= ~CONTACT_TANGENTIAL_MODEL;
      if (!scdata.contact_history) return;
      double * const fs = &scdata.contact_history[history_offset_];
      fs[0] = fs[1] = fs[2] = 0.0;
    }

    inline void beginPass(SurfacesIntersectData &, ForceData &, ForceData &) {}
    inline void endPass(SurfacesIntersectData &, ForceData &, ForceData &) {}

  private:
    double ** coeffFrict_;
    bool bonded_;          // state4Tangential 1
    int history_offset_;
  };

}
}

#endif // TANGENTIAL_MODEL_WALTON_COULOMB_H_
#endif
