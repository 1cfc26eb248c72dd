// SPDX-License-Identifier: MIT
// Kernel parameters as smooth functions of the conditions: a random-effects meta-regression of
// per-group estimates y_g (logit of the mean, log of the precision) with standard errors s_g,
//   y_g = z_g . c + u_g + e_g,  u_g ~ N(0, tau^2),  e_g ~ N(0, s_g^2),
// tau^2 by the method of moments (DerSimonian and Laird 1986, in its regression form: Raudenbush
// 2009, "Analyzing effect sizes: random-effects models", Handbook of Research Synthesis, 2nd ed.),
// then weighted least squares with weights 1 / (s_g^2 + tau^2). Cov(c) = (Z' W Z)^-1; a new
// condition's prediction interval is z.c +- t_(G-p) sqrt(z' Cov z + tau^2).
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace admix::fit {

struct MetaRegression {
  Eigen::VectorXd coefficients;
  Eigen::MatrixXd covariance;
  double tau2 = 0.0;
  double deviance = 0.0;  // sum of w (y - z.c)^2 with the final weights
  int dof = 0;
};

// Z: G x p design, y: G responses, se: their standard errors.
MetaRegression meta_regression(const Eigen::MatrixXd& z, const Eigen::VectorXd& y, const Eigen::VectorXd& se);

// Columns kept from a candidate design: those that vary over the groups and add rank, in order,
// while at least one residual degree of freedom remains. `notes` receives why others were dropped.
std::vector<int> select_columns(const Eigen::MatrixXd& candidates, const std::vector<std::string>& names,
                                std::string& notes);

}  // namespace admix::fit
