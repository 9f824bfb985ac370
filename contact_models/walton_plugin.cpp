/* ----------------------------------------------------------------------
   Registers the walton / walton_coulomb contact models with the stock
   (Debian) LIGGGHTS 3.8 at load time: the model names go into
   ContactModels::Factory, and each normal x tangential combination into
   the pair and wall style factories (the same thing LIGGGHTS' own
   RegisterGranularStyles does for its built-in models, granular_styles.h).
   Load it with bin/liggghts (LD_PRELOAD).  GPL-2.0-or-later.
------------------------------------------------------------------------- */

#include "fix_insert_stream.h"   // must precede pair_gran_base.h (predefined-insertion stub)
#include "granular_styles.h"

#include <cstdio>

using namespace LAMMPS_NS;
using namespace LIGGGHTS;
using namespace LIGGGHTS::ContactModels;

namespace {

template<typename T>
PairStyles::IGranularPairStyle * create_pair(LAMMPS * lmp, PairGran * parent, const int64_t hash)
{ return new T(lmp, parent, hash); }

template<typename T>
Walls::IGranularWall * create_wall(LAMMPS * lmp, FixWallGran * parent, const int64_t hash)
{ return new T(lmp, parent, hash); }

template<int NORMAL, int TANGENTIAL>
void register_combination()
{
  typedef GranStyle<NORMAL, TANGENTIAL, COHESION_OFF, ROLLING_OFF, SURFACE_DEFAULT> Style;
  typedef ContactModel<Style> CModel;
  PairStyles::Factory::instance().addStyle("gran", Style::HASHCODE,
      &create_pair<PairStyles::Granular<CModel> >);
  Walls::Factory::instance().addStyle("gran", Style::HASHCODE,
      &create_wall<Walls::Granular<CModel> >);
}

struct RegisterWaltonModels {
  RegisterWaltonModels()
  {
    ContactModels::Factory & models = ContactModels::Factory::instance();
    models.addNormalModel("walton", WALTON);
    models.addTangentialModel("walton_coulomb", TANGENTIAL_WALTON_COULOMB);

    register_combination<WALTON, TANGENTIAL_WALTON_COULOMB>();
    register_combination<WALTON, TANGENTIAL_HISTORY>();
    register_combination<WALTON, TANGENTIAL_OFF>();
  }
};

RegisterWaltonModels register_walton_models;

}

// lets bin/liggghts and the tests check which plugin build is loaded
extern "C" __attribute__((visibility("default"))) const char * walton_plugin_version()
{ return WALTON_PLUGIN_VERSION; }
