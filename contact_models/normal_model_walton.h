/* ----------------------------------------------------------------------
   Normal contact law "walton": Walton–Braun linear hysteresis, with the
   adhesive (simplified Luding) variant selected per type pair by
   adhesionRatio = alpha_c.  Reference: ../shared/reference/contact_laws.md
   sections 1–3 and 5.  GPL-2.0-or-later, like LIGGGHTS.

   Stiffnesses (section 1), per contact, for grains A and B:
     k_n^X = E_n^X R^X        (a wall/obstacle uses the touching grain's R)
     k1 = 2 k_n^A k_n^B / (k_n^A + k_n^B)      loading
     k2 = k1 / e_n^2                           un/reloading
     k3 = alpha_c k1                           adhesive branch (slope -k3)
     k_s = harmonic mean of nu^X k_n^X         (handed to walton_coulomb)

   History: delta_c (plastic overlap: where the k2 line crosses F_n = 0),
   state [, delta_prev: stateClassification 1 only].  With
   f2 = k2 (delta - delta_c) the trial force on the k2 line, the default
   (stateClassification 0, trial_force; decision 0005):

   | state | condition                    | F_n       | delta_c update          | k_s used (sidata.kt)  |
   |-------|------------------------------|-----------|-------------------------|-----------------------|
   | 1     | f2 >= k1 delta               | k1 delta  | delta (1 - k1/k2)       | k_s                   |
   | 2     | 0 < f2 < k1 delta            | f2        | kept                    | k_s k2/k1             |
   | 3     | alpha_c = 0 and f2 <= 0      | 0         | kept                    | 0                     |
   | 3     | -k3 delta < f2 <= 0          | f2 (< 0)  | kept                    | k_s k2/k1 (*)         |
   | 4     | f2 <= -k3 delta              | -k3 delta | delta (k2 + k3) / k2    | k_s k2/k1 (*)         |

   (*) adhesiveTangentialStiffness 1 (k1): plain k_s in the adhesive
   states 3 and 4 (state 2 keeps k_s k2/k1, contact_laws.md section 4).

   stateClassification 1 (overlap_rate): the same lines, F_n and delta_c
   updates per state, but the state is taken from the study's table read
   literally, by the sign of rate = delta - delta_prev (state_by_rate
   below): at most one transition per step (1 -> 2 -> 3 where the first
   separating step crosses delta_c), no clipping to the k1 / -k3 envelope.
   It needs delta_prev in the history, added only when the property is 1
   where pair_style / fix wall/gran create the model (else an error at
   set-up).  Both readings agree, bit for bit, while each step crosses at
   most one of the k1, 0, -k3 lines (reversals inside states 1 and 4
   included); they differ when one step crosses two (a fast separation
   from state 2 past the -k3 line: trial_force goes to 4, the table to 3
   with F_n below -k3 delta and delta_c kept).  Decision 0029.

   Tracking delta_c in state 1 (the k2 line through the current point) is
   the state table of contact_laws.md written without the overlap-rate
   sign: on the first separating step f2 < k1 delta, so 1 -> 2 with
   delta_c = delta_max (1 - k1/k2); 2 -> 1 when f2 reaches k1 delta; 2 -> 3
   once delta <= delta_c; 3 <-> 4 on the k3 line, where delta_c follows
   the current point.  The contact ends when delta <= 0 (LIGGGHTS calls
   surfacesClose and the history is reset).

   Largest attraction of the contact (section 3), kept up to date with
   delta_c (it changes exactly in states 1 and 4, where the study says
   F_n^adh is re-determined):
     F_n^adh = -k3 k2 delta_c / (k2 + k3) = -k1 delta_c a r / (r + a),
     with r = k2/k1 = 1/e_n^2 and a = k3/k1 = alpha_c.
   It is handed to the tangential model in sidata.Ft (a field that no
   shipped LIGGGHTS model uses) and the state-dependent tangential stiffness
   in sidata.kt:  k_s (state 1), k_s k2/k1 (states 2, 3 adhesive, 4; k_s
   in 3 adhesive and 4 with adhesiveTangentialStiffness 1),
   0 (state 3 of the non-adhesive law).  No viscous damping.

   Primitive (plane) walls are one-sided: a plane contact keeps its first
   normal (3 more history values, walls only), so a grain pressed past its
   centre into a soft wall is still pushed back (LIGGGHTS' planes are
   two-sided; the study's walls are solid boxes).  Once the centre has
   crossed, deltan = R + |d| and everything the surface model derived from
   the flipped normal is recomputed from the kept one: vn, cri = R - deltan/2,
   wr and the slip velocity vtr (the tangential force and its torque).

   Time-step guard (section 5): at the first force computation, and again
   whenever grains are inserted or the time step changes, every grain i and
   every type j (a type without atoms is a wall: mirror grain of radius
   R_i) give dt_crit = min( sqrt(m_i / max(k2, k3)), sqrt(J_i / (k_s2 R_i^2)) ),
   J = 2/5 m R^2, k_s2 = k_s k2/k1 (state 2's, the largest with either
   adhesiveTangentialStiffness).  The run stops if
   timestep > criticalTimeStepFactor * dt_crit (optional global scalar
   property, default 0.5; see README "Time step").

   Switches (optional global scalars, 0 = default = absent; decision 0029):
     adhesiveTangentialStiffness  0 k2_over_k1 | 1 k1
     stateClassification          0 trial_force | 1 overlap_rate
   (state4Tangential: tangential model walton_coulomb.)  Any other value
   stops the run at set-up naming the property and its two readings.
------------------------------------------------------------------------- */

#ifdef NORMAL_MODEL
NORMAL_MODEL(WALTON,walton,40)
#else
#ifndef NORMAL_MODEL_WALTON_H_
#define NORMAL_MODEL_WALTON_H_

#include "contact_models.h"
#include "normal_model_base.h"
#include "walton_properties.h"
#include <cmath>
#include <cstdio>
#include <vector>
#include "atom.h"
#include "comm.h"
#include "force.h"
#include "update.h"
#include "error.h"
#include "global_properties.h"

namespace LIGGGHTS {
namespace ContactModels {

  template<>
  class NormalModel<WALTON> : public NormalModelBase
  {
  public:
    NormalModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase * c) :
      NormalModelBase(lmp, hsetup, c),
      cmb_(c),
      stiffnessModulus_(NULL), stiffnessRatio_(NULL),
      k2_over_k1_(NULL), alpha_(NULL),
      one_minus_k1_over_k2_(NULL), k4_over_k2_(NULL), adhesion_factor_(NULL),
      kt_adhesive_ratio_(NULL), by_rate_(false),
      max_type_(0), checked_natoms_(-1), checked_dt_(-1.0)
    {
      history_offset_ = hsetup->add_history_value("walton_delta_c", "0");
      hsetup->add_history_value("walton_state", "0");
      c->add_history_offset("walton_delta_c", history_offset_);
      // walls only: the normal the contact was created with (one-sided planes)
      wall_normal_offset_ = -1;
      if (c->is_wall()) {
        wall_normal_offset_ = hsetup->add_history_value("walton_wall_nx", "0");
        hsetup->add_history_value("walton_wall_ny", "0");
        hsetup->add_history_value("walton_wall_nz", "0");
      }
      // stateClassification 1 (overlap_rate) only: the overlap of the step
      // before (the rate's sign).  The history's layout is fixed here, when
      // pair_style / fix wall/gran creates the model, so the property must be
      // defined before those lines; without it the history is unchanged.
      prev_offset_ = -1;
      if (WaltonProperties::choice_on_at_creation(lmp, "stateClassification", "model walton"))
        prev_offset_ = hsetup->add_history_value("walton_delta_prev", "0");
    }

    ~NormalModel()
    {
      WaltonProperties::free_matrix(k2_over_k1_);
      WaltonProperties::free_matrix(one_minus_k1_over_k2_);
      WaltonProperties::free_matrix(k4_over_k2_);
      WaltonProperties::free_matrix(adhesion_factor_);
      WaltonProperties::free_matrix(kt_adhesive_ratio_);
    }

    inline void registerSettings(Settings &) {}
    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}

    inline void connectToProperties(PropertyRegistry & registry)
    {
      WaltonProperties::connect_walton(registry, "model walton",
                                       stiffnessModulus_, stiffnessRatio_,
                                       coefficientRestitution_, alpha_);
      // per type pair constants, so the hot path has no division by e_n
      max_type_ = registry.max_type();   // atom and wall types in use
      const int n = max_type_ + 1;
      WaltonProperties::free_matrix(k2_over_k1_);
      WaltonProperties::free_matrix(one_minus_k1_over_k2_);
      WaltonProperties::free_matrix(k4_over_k2_);
      WaltonProperties::free_matrix(adhesion_factor_);
      WaltonProperties::free_matrix(kt_adhesive_ratio_);
      // switches (decision 0029), checked at every set-up like the properties
      const int kt_k1 = WaltonProperties::choice(lmp, "adhesiveTangentialStiffness", "model walton",
                                                 "k2_over_k1", "k1");
      by_rate_ = WaltonProperties::choice(lmp, "stateClassification", "model walton",
                                          "trial_force", "overlap_rate") == 1;
      if (by_rate_ && prev_offset_ < 0)
        error->all(FLERR, "model walton: stateClassification 1 (overlap_rate) keeps the previous "
                          "overlap in the contact history, whose layout is fixed when the model is "
                          "created: define fix property/global stateClassification before pair_style "
                          "and fix wall/gran");
      k2_over_k1_ = WaltonProperties::new_matrix(n);
      one_minus_k1_over_k2_ = WaltonProperties::new_matrix(n);
      k4_over_k2_ = WaltonProperties::new_matrix(n);
      adhesion_factor_ = WaltonProperties::new_matrix(n);
      kt_adhesive_ratio_ = WaltonProperties::new_matrix(n);
      for (int i = 1; i < n; i++)
        for (int j = 1; j < n; j++) {
          const double e = coefficientRestitution_[i][j];
          const double r = 1.0 / (e * e);          // k2/k1
          const double a = alpha_[i][j];           // k3/k1
          k2_over_k1_[i][j] = r;
          one_minus_k1_over_k2_[i][j] = 1.0 - e * e;
          k4_over_k2_[i][j] = (r + a) / r;         // (k2 + k3)/k2
          adhesion_factor_[i][j] = a * r / (r + a); // k3 k2 / ((k2 + k3) k1)
          kt_adhesive_ratio_[i][j] = kt_k1 ? 1.0 : r; // k_s multiplier, adhesive states 3, 4
        }
      safety_factor_ = WaltonProperties::critical_time_step_factor(lmp, "model walton");
      checked_natoms_ = -1;                        // re-check at the next pass
    }

    inline double stressStrainExponent() { return 1.; }

    inline void surfacesIntersect(SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
      const int itype = sidata.itype;
      const int jtype = sidata.jtype;
      const double radi = sidata.radi;
      if (sidata.is_wall && sidata.j < 0 && wall_normal_offset_ >= 0)
        one_sided_plane(sidata);
      const double deltan = sidata.deltan;
      const double radj = sidata.is_wall ? sidata.radi : sidata.radj; // mirror grain

      double k1, ks;
      stiffnesses(itype, jtype, radi, radj, k1, ks);
      const double r21 = k2_over_k1_[itype][jtype];
      const double k2 = k1 * r21;
      const double k3 = k1 * alpha_[itype][jtype];

      if (sidata.contact_flags) *sidata.contact_flags |= CONTACT_NORMAL_MODEL;
      double * const history = &sidata.contact_history[history_offset_];
      double delta_c = history[0];

      double Fn, kt;
      int state;
      const double f2 = k2 * (deltan - delta_c);
      const double f1 = k1 * deltan;
      const double kta = ks * kt_adhesive_ratio_[itype][jtype];  // k_s k2/k1, or k_s (switch)
      if (by_rate_) {
        // stateClassification 1: the state table read literally (below)
        state = state_by_rate(history, deltan, f1, f2, k3);
        switch (state) {
          case 1:  Fn = f1; kt = ks;
                   delta_c = deltan * one_minus_k1_over_k2_[itype][jtype]; break;
          case 2:  Fn = f2; kt = ks * r21; break;
          case 3:  if (k3 <= 0.0) { Fn = 0.0; kt = 0.0; } else { Fn = f2; kt = kta; } break;
          default: Fn = -k3 * deltan; kt = kta;
                   delta_c = deltan * k4_over_k2_[itype][jtype]; break;
        }
      } else if (f2 >= f1) {
        state = 1; Fn = f1; kt = ks;
        delta_c = deltan * one_minus_k1_over_k2_[itype][jtype];
      } else if (f2 > 0.0) {
        state = 2; Fn = f2; kt = ks * r21;
      } else if (k3 <= 0.0) {
        state = 3; Fn = 0.0; kt = 0.0;
      } else if (f2 > -k3 * deltan) {
        state = 3; Fn = f2; kt = kta;
      } else {
        state = 4; Fn = -k3 * deltan; kt = kta;
        delta_c = deltan * k4_over_k2_[itype][jtype];
      }

      if (sidata.computeflag && sidata.shearupdate) {
        history[0] = delta_c;
        history[1] = (double) state;
        if (prev_offset_ >= 0) sidata.contact_history[prev_offset_] = deltan;
      }

      sidata.Fn = Fn;
      sidata.Ft = -k1 * adhesion_factor_[itype][jtype] * delta_c; // F_n^adh <= 0
      sidata.kn = k1;
      sidata.kt = kt;
      sidata.gamman = 0.0;
      sidata.gammat = 0.0;

      if (sidata.is_wall) {
        const double Fn_ = Fn * sidata.area_ratio;
        i_forces.delta_F[0] += Fn_ * sidata.en[0];
        i_forces.delta_F[1] += Fn_ * sidata.en[1];
        i_forces.delta_F[2] += Fn_ * sidata.en[2];
      } else {
        const double fx = Fn * sidata.en[0];
        const double fy = Fn * sidata.en[1];
        const double fz = Fn * sidata.en[2];
        i_forces.delta_F[0] += fx;
        i_forces.delta_F[1] += fy;
        i_forces.delta_F[2] += fz;
        j_forces.delta_F[0] -= fx;
        j_forces.delta_F[1] -= fy;
        j_forces.delta_F[2] -= fz;
      }
    }

    inline void surfacesClose(SurfacesCloseData & scdata, ForceData &, ForceData &)
    {
      if (scdata.contact_flags) *scdata.contact_flags &= ~CONTACT_NORMAL_MODEL;
      if (!scdata.contact_history) return;
      double * const history = &scdata.contact_history[history_offset_];
      history[0] = 0.0;
      history[1] = 0.0;
      if (prev_offset_ >= 0) scdata.contact_history[prev_offset_] = 0.0;
      if (wall_normal_offset_ >= 0) {
        double * const n0 = &scdata.contact_history[wall_normal_offset_];
        n0[0] = n0[1] = n0[2] = 0.0;
      }
    }

    // called once per pair-force pass on every rank (collective-safe)
    inline void beginPass(SurfacesIntersectData &, ForceData &, ForceData &)
    {
      if (cmb_->is_wall()) return;
      // deleted grains cannot lower dt_crit: re-check on insertion or a new step only
      if (atom->natoms > checked_natoms_ || update->dt != checked_dt_) {
        check_time_step();
        checked_natoms_ = atom->natoms;
        checked_dt_ = update->dt;
      } else if (atom->natoms < checked_natoms_) {
        checked_natoms_ = atom->natoms;
      }
    }
    inline void endPass(SurfacesIntersectData &, ForceData &, ForceData &) {}

  private:
    // stateClassification 1 (overlap_rate): the study's state table
    // (contact_laws.md sections 2, 3) read literally, the transitions taken
    // by the sign of the overlap rate between the last two steps, at most one
    // per step (but 1 -> 2 -> 3 when the first separating step already
    // crosses delta_c), and no clipping to the k1 / -k3 envelope:
    //   0 (new) -> 1;  1, rate < 0 -> 2 (delta_c = delta_max (1 - k1/k2):
    //   the value kept at the previous step in 1);  2, rate > 0, f2 >= k1 delta
    //   -> 1;  2, rate < 0, f2 <= 0 -> 3;  3, rate > 0, f2 > 0 -> 2;
    //   3, rate < 0, alpha_c > 0, f2 <= -k3 delta -> 4;  4, rate > 0 -> 3.
    // A zero rate keeps the state.  f2 uses the kept delta_c.
    inline int state_by_rate(const double * history, double deltan, double f1, double f2, double k3) const
    {
      const double rate = deltan - history[prev_offset_ - history_offset_];
      int state = (int) history[1];
      if (state == 0) state = 1;
      else if (state == 1 && rate < 0.0) state = 2;
      else if (state == 2 && rate > 0.0 && f2 >= f1) state = 1;
      else if (state == 2 && rate < 0.0 && f2 <= 0.0) state = 3;
      else if (state == 3 && rate > 0.0 && f2 > 0.0) state = 2;
      else if (state == 3 && rate < 0.0 && k3 > 0.0 && f2 <= -k3 * deltan) state = 4;
      else if (state == 4 && rate > 0.0) state = 3;
      if (state == 2 && rate < 0.0 && f2 <= 0.0) state = 3;   // 1 -> 2 -> 3 in one step
      return state;
    }

    // LIGGGHTS' primitive planes are two-sided (primitive_wall_definitions.h):
    // a grain pressed past its centre into a soft wall would be pushed out of
    // the far side.  The study's walls are solid boxes; here a plane contact
    // keeps the normal it was created with, and a reversed normal means the
    // centre has crossed: overlap 2R - (R - |d|) = R + |d|, normal restored.
    // (Planes only, sidata.j < 0: a mesh contact's normal turns legitimately
    // around a triangle's edges.)
    inline void one_sided_plane(SurfacesIntersectData & sidata) const
    {
      double * const n0 = &sidata.contact_history[wall_normal_offset_];
      if (n0[0] == 0.0 && n0[1] == 0.0 && n0[2] == 0.0) {
        if (sidata.computeflag && sidata.shearupdate) {
          n0[0] = sidata.en[0]; n0[1] = sidata.en[1]; n0[2] = sidata.en[2];
        }
        return;
      }
      if (n0[0] * sidata.en[0] + n0[1] * sidata.en[1] + n0[2] * sidata.en[2] < 0.0) {
        sidata.deltan = 2.0 * sidata.radi - sidata.deltan;
        const double enx = -sidata.en[0];
        const double eny = -sidata.en[1];
        const double enz = -sidata.en[2];
        sidata.en[0] = enx; sidata.en[1] = eny; sidata.en[2] = enz;
        // The surface model ran before us on the flipped geometry: vn has the
        // wrong sign, and cri = R - deltan/2 and the rotational part of the
        // slip velocity (its sign and arm) were taken on the wrong side, so
        // tangential models would slide and torque with them.  Recomputed
        // here from the kept normal, with surface_model_default.h's
        // conventions: contact point at the centre - cri en, wr = cri omega /r,
        // vtr = vt + delta x wr = vt + cri (en x omega) for delta = r en.
        // (sidata.delta is left as LIGGGHTS' geometry: plane point to centre.)
        const double * const vi = sidata.v_i;
        const double * const vj = sidata.v_j;
        const double * const w = sidata.omega_i;
        const double vr1 = vi[0] - vj[0];
        const double vr2 = vi[1] - vj[1];
        const double vr3 = vi[2] - vj[2];
        const double vn = vr1 * enx + vr2 * eny + vr3 * enz;
        const double vt1 = vr1 - vn * enx;
        const double vt2 = vr2 - vn * eny;
        const double vt3 = vr3 - vn * enz;
        const double cri = sidata.radi - 0.5 * sidata.deltan;
        const double rinv = sidata.rinv;
        sidata.vn = vn;
        sidata.cri = cri;
        sidata.wr1 = cri * w[0] * rinv;
        sidata.wr2 = cri * w[1] * rinv;
        sidata.wr3 = cri * w[2] * rinv;
        sidata.vtr1 = vt1 + cri * (eny * w[2] - enz * w[1]);
        sidata.vtr2 = vt2 + cri * (enz * w[0] - enx * w[2]);
        sidata.vtr3 = vt3 + cri * (enx * w[1] - eny * w[0]);
      }
    }

    // section 1: k_n^X = E_n^X R^X, k_s^X = nu^X k_n^X, springs in series
    inline void stiffnesses(int itype, int jtype, double radi, double radj, double & k1, double & ks) const
    {
      const double kni = stiffnessModulus_[itype] * radi;
      const double knj = stiffnessModulus_[jtype] * radj;
      k1 = 2.0 * kni * knj / (kni + knj);
      const double ksi = stiffnessRatio_[itype] * kni;
      const double ksj = stiffnessRatio_[jtype] * knj;
      ks = (ksi + ksj > 0.0) ? 2.0 * ksi * ksj / (ksi + ksj) : 0.0;
    }

    void check_time_step()
    {
      const int ntypes = max_type_;
      std::vector<double> rmax_local(ntypes + 1, 0.0), rmax(ntypes + 1, 0.0);
      const int nlocal = atom->nlocal;
      const int * const type = atom->type;
      const double * const radius = atom->radius;
      const double * const rmass = atom->rmass;
      if (!radius || !rmass)
        error->all(FLERR, "model walton needs atom_style sphere (per-atom radius and mass)");
      for (int i = 0; i < nlocal; i++) {
        if (type[i] > ntypes)
          error->one(FLERR, "model walton: atom type above the types known at set-up");
        if (radius[i] > rmax_local[type[i]]) rmax_local[type[i]] = radius[i];
      }
      MPI_Allreduce(&rmax_local[0], &rmax[0], ntypes + 1, MPI_DOUBLE, MPI_MAX, world);

      struct { double dt; int pair; } local_min = { 1.0e300, 0 }, global_min;
      for (int i = 0; i < nlocal; i++) {
        const int it = type[i];
        const double ri = radius[i];
        const double mi = rmass[i];
        for (int jt = 1; jt <= ntypes; jt++) {
          const double rj = rmax[jt] > 0.0 ? rmax[jt] : ri;  // no atoms: wall type
          double k1, ks;
          stiffnesses(it, jt, ri, rj, k1, ks);
          const double k2 = k1 * k2_over_k1_[it][jt];
          const double k3 = k1 * alpha_[it][jt];
          const double kmax = k2 > k3 ? k2 : k3;
          double dt = sqrt(mi / kmax);
          const double ks2 = ks * k2_over_k1_[it][jt];
          if (ks2 > 0.0) {
            const double dt_ro = sqrt(0.4 * mi / ks2);   // J/(k_s2 R^2), J = 2/5 m R^2
            if (dt_ro < dt) dt = dt_ro;
          }
          if (dt < local_min.dt) { local_min.dt = dt; local_min.pair = it * (ntypes + 1) + jt; }
        }
      }
      MPI_Allreduce(&local_min, &global_min, 1, MPI_DOUBLE_INT, MPI_MINLOC, world);
      if (atom->natoms == 0 || global_min.dt >= 1.0e299) return;

      const int ti = global_min.pair / (ntypes + 1), tj = global_min.pair % (ntypes + 1);
      const double dt = update->dt;
      const double safe = safety_factor_ * global_min.dt;
      static char msg[512];   // static: LIGGGHTS may print the message again after this frame is gone
      snprintf(msg, sizeof(msg),
               "walton: timestep %.6g s, dt_crit %.6g s (sqrt(m/k2), types %d-%d), "
               "safe step %.6g s = %.3g x dt_crit, timestep/dt_crit = %.4g",
               dt, global_min.dt, ti, tj, safe, safety_factor_, dt / global_min.dt);
      if (comm->me == 0 && (global_min.dt != reported_dt_crit_ || dt != reported_dt_)) {
        if (screen) fprintf(screen, "%s\n", msg);
        if (logfile) fprintf(logfile, "%s\n", msg);
      }
      reported_dt_crit_ = global_min.dt;
      reported_dt_ = dt;
      if (dt > safe) {
        static char err[640];  // static: see walton_properties.h
        snprintf(err, sizeof(err),
                 "walton: timestep %.6g s exceeds the safe step %.6g s "
                 "(criticalTimeStepFactor %.3g x dt_crit %.6g s for types %d-%d); "
                 "lower 'timestep'", dt, safe, safety_factor_, global_min.dt, ti, tj);
        error->all(FLERR, err);
      }
    }

    ContactModelBase * cmb_;
    double * stiffnessModulus_;
    double * stiffnessRatio_;
    double ** coefficientRestitution_;
    double ** k2_over_k1_;
    double ** alpha_;
    double ** one_minus_k1_over_k2_;
    double ** k4_over_k2_;
    double ** adhesion_factor_;
    double ** kt_adhesive_ratio_;   // k2/k1, or 1 with adhesiveTangentialStiffness 1
    bool by_rate_;                  // stateClassification 1
    double safety_factor_;
    int history_offset_;
    int wall_normal_offset_;
    int prev_offset_;               // the previous overlap (stateClassification 1 only), else -1
    int max_type_;
    bigint checked_natoms_;
    double checked_dt_;
    double reported_dt_crit_ = -1.0, reported_dt_ = -1.0;
  };

}
}

#endif // NORMAL_MODEL_WALTON_H_
#endif
