// Binds a generated robot namespace to dyncheck::Api.
#pragma once

#include "checks.hpp"

#define DYNCHECK_BIND(NS)                                                                                     \
  [] {                                                                                                        \
    dyncheck::Api<NS::kNv, NS::kNumFrames> api;                                                               \
    api.ee_placement = [](const NS::VectorQ& q, Eigen::Matrix3d& R, Eigen::Vector3d& p) {                     \
      NS::Placement m;                                                                                        \
      NS::ee_placement(q, m);                                                                                 \
      R = m.rotation;                                                                                         \
      p = m.translation;                                                                                      \
    };                                                                                                        \
    api.ee_jacobian = [](const NS::VectorQ& q, NS::Matrix6Q& J) {                                             \
      NS::Placement m;                                                                                        \
      NS::ee_jacobian(q, m, J);                                                                               \
    };                                                                                                        \
    api.ee_velocity_derivatives = &NS::ee_velocity_derivatives;                                               \
    api.rnea = &NS::rnea;                                                                                     \
    api.nle = &NS::nle;                                                                                       \
    api.gravity = &NS::gravity;                                                                               \
    api.crba = &NS::crba;                                                                                     \
    api.minv = &NS::minv;                                                                                     \
    api.aba = &NS::aba;                                                                                       \
    api.rnea_derivatives = &NS::rnea_derivatives;                                                             \
    api.gravity_derivatives = &NS::gravity_derivatives;                                                       \
    api.aba_derivatives = &NS::aba_derivatives;                                                               \
    api.node_derivatives = [](const NS::VectorQ& q, const NS::VectorQ& v, const NS::VectorQ& tau, auto& out) {  \
      NS::NodeData d;                                                                                         \
      NS::node_derivatives(q, v, tau, d);                                                                     \
      out = {d.ddq, d.g, d.dddq_dq, d.dddq_dv, d.Minv, d.dg_dq, d.ee.rotation, d.ee.translation,              \
             d.ee_linear_velocity, d.ee_jacobian, d.ee_dvel_dq, d.ee_dvel_dv};                                \
    };                                                                                                        \
    api.lower = NS::kLowerPositionLimit;                                                                      \
    api.upper = NS::kUpperPositionLimit;                                                                      \
    return api;                                                                                               \
  }()
