/* ----------------------------------------------------------------------
   Property creators and range checks shared by the walton normal model and
   the walton_coulomb tangential model.  Keys (deck interface):
     stiffnessModulus       peratomtype      E_n  (Pa)      > 0
     stiffnessRatio         peratomtype      nu   (-)       >= 0
     coefficientRestitution peratomtypepair  e_n  (-)       in (0, 1]
     coefficientFriction    peratomtypepair  tan(phi) (-)   >= 0
     adhesionRatio          peratomtypepair  alpha_c (-)    >= 0, optional (0)
     criticalTimeStepFactor scalar           C_t  (-)       in (0, 2], optional (0.5)
   Switches the reference leaves open (optional scalars, 0 or 1; absent = 0,
   today's reading; decks key materials.choices.*, decision 0029):
     adhesiveTangentialStiffness scalar  0 k2_over_k1 | 1 k1          (walton)
     stateClassification         scalar  0 trial_force | 1 overlap_rate (walton)
     state4Tangential            scalar  0 net_normal | 1 bonded      (walton_coulomb)
   Errors name the property and the type or type pair, at set-up.
------------------------------------------------------------------------- */
#ifndef WALTON_PROPERTIES_H_
#define WALTON_PROPERTIES_H_

#include "global_properties.h"
#include "property_registry.h"
#include "fix_property_global.h"
#include "modify.h"
#include "error.h"
#include "lammps.h"
#include "atom.h"
#include <cstdio>

namespace WaltonProperties {

  inline double ** new_matrix(int n)
  {
    double ** m = new double*[n];
    m[0] = new double[n * n];
    for (int i = 0; i < n; i++) {
      m[i] = m[0] + i * n;
      for (int j = 0; j < n; j++) m[i][j] = 0.0;
    }
    return m;
  }

  inline void free_matrix(double ** & m)
  {
    if (!m) return;
    delete [] m[0];
    delete [] m;
    m = NULL;
  }

  // --- creators (signature required by PropertyRegistry) -----------------
  inline VectorProperty * createStiffnessModulus(PropertyRegistry & r, const char * caller, bool)
  { return MODEL_PARAMS::createPerTypeProperty(r, "stiffnessModulus", caller, false); }

  inline VectorProperty * createStiffnessRatio(PropertyRegistry & r, const char * caller, bool)
  { return MODEL_PARAMS::createPerTypeProperty(r, "stiffnessRatio", caller, false); }

  // own creator (not MODEL_PARAMS::createCoeffRest, which rejects e_n <= 0.05)
  inline MatrixProperty * createRestitution(PropertyRegistry & r, const char * caller, bool)
  { return MODEL_PARAMS::createPerTypePairProperty(r, "coefficientRestitution", caller, false); }

  inline MatrixProperty * createFriction(PropertyRegistry & r, const char * caller, bool)
  { return MODEL_PARAMS::createPerTypePairProperty(r, "coefficientFriction", caller, false); }

  // optional: without a fix adhesionRatio every pair is non-adhesive
  inline MatrixProperty * createAdhesionRatio(PropertyRegistry & r, const char * caller, bool)
  {
    LAMMPS_NS::LAMMPS * lmp = r.getLAMMPS();
    if (lmp->modify->find_fix_property("adhesionRatio", "property/global", "peratomtypepair", 0, 0, caller, false))
      return MODEL_PARAMS::createPerTypePairProperty(r, "adhesionRatio", caller, false);
    const int n = r.max_type() + 1;
    return new MatrixProperty(n, n);
  }

  // --- range checks ------------------------------------------------------
  inline LAMMPS_NS::FixPropertyGlobal * find(LAMMPS_NS::LAMMPS * lmp, const char * name,
                                             const char * style, int len, const char * caller, bool required)
  {
    return static_cast<LAMMPS_NS::FixPropertyGlobal *>(
        lmp->modify->find_fix_property(name, "property/global", style, len, len, caller, required));
  }

  inline double type_value(LAMMPS_NS::LAMMPS * lmp, const char * name, int i, const char * caller)
  {
    return find(lmp, name, "peratomtype", lmp->atom->ntypes, caller, true)->compute_vector(i - 1);
  }

  // value of a per-pair property, or fallback when the optional fix is absent
  inline double pair_value(LAMMPS_NS::LAMMPS * lmp, const char * name, int i, int j,
                           const char * caller, double fallback)
  {
    LAMMPS_NS::FixPropertyGlobal * f = find(lmp, name, "peratomtypepair", lmp->atom->ntypes, caller, false);
    return f ? f->compute_array(i - 1, j - 1) : fallback;
  }

  inline void fail_type(LAMMPS_NS::LAMMPS * lmp, const char * caller, const char * name,
                        int i, double v, const char * range)
  {
    static char msg[512];   // static: LIGGGHTS may print the message again after this frame is gone
    snprintf(msg, sizeof(msg), "%s: %s of atom type %d is %g, allowed %s", caller, name, i, v, range);
    lmp->error->all(FLERR, msg);
  }

  inline void fail_pair(LAMMPS_NS::LAMMPS * lmp, const char * caller, const char * name,
                        int i, int j, double v, const char * range)
  {
    static char msg[512];   // static: LIGGGHTS may print the message again after this frame is gone
    snprintf(msg, sizeof(msg), "%s: %s of type pair (%d,%d) is %g, allowed %s", caller, name, i, j, v, range);
    lmp->error->all(FLERR, msg);
  }

  inline void connect_walton(PropertyRegistry & registry, const char * caller,
                             double * & E, double * & nu, double ** & e, double ** & alpha)
  {
    registry.registerProperty("stiffnessModulus", &createStiffnessModulus);
    registry.registerProperty("stiffnessRatio", &createStiffnessRatio);
    registry.registerProperty("coefficientRestitution", &createRestitution);
    registry.registerProperty("adhesionRatio", &createAdhesionRatio);
    registry.connect("stiffnessModulus", E, caller);
    registry.connect("stiffnessRatio", nu, caller);
    registry.connect("coefficientRestitution", e, caller);
    registry.connect("adhesionRatio", alpha, caller);

    // check every atom type the deck defines, used yet or not (the
    // registry's tables only cover the types in use)
    LAMMPS_NS::LAMMPS * lmp = registry.getLAMMPS();
    const int n = lmp->atom->ntypes;
    for (int i = 1; i <= n; i++) {
      const double Ei = type_value(lmp, "stiffnessModulus", i, caller);
      const double nui = type_value(lmp, "stiffnessRatio", i, caller);
      if (!(Ei > 0.0)) fail_type(lmp, caller, "stiffnessModulus (E_n, Pa)", i, Ei, "> 0");
      if (!(nui >= 0.0)) fail_type(lmp, caller, "stiffnessRatio (nu)", i, nui, ">= 0");
      for (int j = 1; j <= n; j++) {
        const double eij = pair_value(lmp, "coefficientRestitution", i, j, caller, 0.5);
        const double aij = pair_value(lmp, "adhesionRatio", i, j, caller, 0.0);
        if (!(eij > 0.0 && eij <= 1.0))
          fail_pair(lmp, caller, "coefficientRestitution (e_n)", i, j, eij, "0 < e_n <= 1");
        if (!(aij >= 0.0))
          fail_pair(lmp, caller, "adhesionRatio (alpha_c)", i, j, aij, ">= 0");
      }
    }
  }

  inline void connect_friction(PropertyRegistry & registry, const char * caller, double ** & mu)
  {
    registry.registerProperty("coefficientFriction", &createFriction);
    registry.connect("coefficientFriction", mu, caller);
    LAMMPS_NS::LAMMPS * lmp = registry.getLAMMPS();
    const int n = lmp->atom->ntypes;
    for (int i = 1; i <= n; i++)
      for (int j = 1; j <= n; j++) {
        const double mij = pair_value(lmp, "coefficientFriction", i, j, caller, 0.0);
        if (!(mij >= 0.0))
          fail_pair(lmp, caller, "coefficientFriction (tan phi)", i, j, mij, ">= 0");
      }
  }

  inline double critical_time_step_factor(LAMMPS_NS::LAMMPS * lmp, const char * caller)
  {
    LAMMPS_NS::FixPropertyGlobal * f = static_cast<LAMMPS_NS::FixPropertyGlobal *>(
        lmp->modify->find_fix_property("criticalTimeStepFactor", "property/global", "scalar", 0, 0, caller, false));
    if (!f) return 0.5;
    const double c = f->compute_scalar();
    if (!(c > 0.0 && c <= 2.0)) {
      static char msg[256];
      snprintf(msg, sizeof(msg), "%s: criticalTimeStepFactor is %g, allowed 0 < C_t <= 2", caller, c);
      lmp->error->all(FLERR, msg);
    }
    return c;
  }

  // --- switches (decision 0029): 0 = the default reading, 1 = the other ---
  inline LAMMPS_NS::FixPropertyGlobal * find_choice(LAMMPS_NS::LAMMPS * lmp, const char * name, const char * caller)
  {
    return static_cast<LAMMPS_NS::FixPropertyGlobal *>(
        lmp->modify->find_fix_property(name, "property/global", "scalar", 0, 0, caller, false));
  }

  // at set-up: the switch's value, 0 when the property is absent; any other
  // value than 0 or 1 stops the run naming the key and its two readings
  inline int choice(LAMMPS_NS::LAMMPS * lmp, const char * name, const char * caller,
                    const char * reading0, const char * reading1)
  {
    LAMMPS_NS::FixPropertyGlobal * f = find_choice(lmp, name, caller);
    if (!f) return 0;
    const double c = f->compute_scalar();
    if (!(c == 0.0 || c == 1.0)) {
      static char msg[384];   // static: see fail_type
      snprintf(msg, sizeof(msg), "%s: %s is %g, allowed 0 (%s, the default) or 1 (%s)",
               caller, name, c, reading0, reading1);
      lmp->error->all(FLERR, msg);
    }
    return (int) c;
  }

  // when a model is created (pair_style, fix wall/gran): whether the switch
  // is already given as 1 (a value checked later, at set-up, by choice())
  inline bool choice_on_at_creation(LAMMPS_NS::LAMMPS * lmp, const char * name, const char * caller)
  {
    LAMMPS_NS::FixPropertyGlobal * f = find_choice(lmp, name, caller);
    return f && f->compute_scalar() == 1.0;
  }
}

#endif
