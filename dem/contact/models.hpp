// The contact sub-models, one list per slot, and how a scene picks one from each. The step
// table of dem/engine.cpp is generated from these lists (every combination with the gas and
// shear flags is instantiated once), so a new model needs no other table.
//
// How to add a sub-model (say Hertz normal): write dem/contact/normal_hertz.hpp with the
// interface of its slot (dem/contact/evaluator.hpp; normal_hooke.hpp is the model to copy), add
// it to the slot's list below, and say in choose_contact_models() when a scene takes it (a
// scene key for it goes in core/scene_schema.cpp). A new slot (rolling resistance) also needs
// its call in ContactEvaluator::operator() and a list here.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include "dem/contact/cohesion_hamaker.hpp"
#include "dem/contact/cohesion_none.hpp"
#include "dem/contact/damping_linear.hpp"
#include "dem/contact/evaluator.hpp"
#include "dem/contact/normal_hooke.hpp"
#include "dem/contact/tangential_cundall_strack.hpp"
#include "dem/contact/tangential_none.hpp"
#include "dem/contact_law.hpp"

namespace bedwave::dem {

template <class... Models>
struct ModelList {};

using NormalModels = ModelList<HookeNormal>;
using DampingModels = ModelList<LinearDamping>;
using TangentialModels = ModelList<NoTangential, CundallStrackTangential>;
using CohesionModels = ModelList<NoCohesion, HamakerCohesion>;

// The models a scene asks for: today the Hooke spring and the linear dashpot always, the
// Cundall-Strack spring for particles.friction > 0, the Hamaker force for
// particles.bond_number > 0 (SPEC 2.1, 2.2).
inline ContactModels choose_contact_models(const ContactParams& p) {
    return {HookeNormal::kName, LinearDamping::kName,
            p.friction() ? CundallStrackTangential::kName : NoTangential::kName,
            p.cohesion() ? HamakerCohesion::kName : NoCohesion::kName};
}

// Calls f.template operator()<M>() for every model M of the list, in order.
template <class... M, class F>
void for_each_model(ModelList<M...>, F&& f) {
    (f.template operator()<M>(), ...);
}

// Calls f.template operator()<M>() for the model M of the list named `name`; a name that is
// not in the list is a programming error (choose_contact_models names listed models only).
template <class... M, class F>
void with_model(ModelList<M...>, std::string_view name, F&& f) {
    const bool found = ((name == M::kName && (f.template operator()<M>(), true)) || ...);
    if (!found) {
        std::string msg = "contact model '";
        msg += name;
        msg += "' is not in its slot's list (dem/contact/models.hpp)";
        throw std::logic_error(msg);
    }
}

// Calls f.template operator()<E>() with E the ContactEvaluator of the named models.
template <class F>
void with_evaluator(const ContactModels& m, F&& f) {
    with_model(NormalModels{}, m.normal, [&]<class N>() {
        with_model(DampingModels{}, m.damping, [&]<class D>() {
            with_model(TangentialModels{}, m.tangential, [&]<class T>() {
                with_model(CohesionModels{}, m.cohesion, [&]<class C>() {
                    f.template operator()<ContactEvaluator<N, D, T, C>>();
                });
            });
        });
    });
}

}  // namespace bedwave::dem
