#pragma once
// Geometry of bearings and attitudes (Zhao & Zelazo Sec. II and IV).
//
// Frame convention (docs/architecture.md, "Frames and names"): R_W_B maps body-frame coordinates to world coordinates,
// v_W = R_W_B * v_B. Agent i's attitude Q_i of the paper is R_W_Bi.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sextant {

/// Orthogonal projection P(x) = I_d - x x^T / |x|^2 onto the complement of x
/// (Zhao & Zelazo Sec. II, before Lemma 1). x must be nonzero.
Eigen::MatrixXd projection(const Eigen::Ref<const Eigen::VectorXd>& x);

/// Applies P(g) to y without forming the matrix: y - g (g^T y) / |g|^2.
Eigen::VectorXd project(const Eigen::Ref<const Eigen::VectorXd>& g,
                        const Eigen::Ref<const Eigen::VectorXd>& y);
/// project(g, y) written into `out` (size of y; no allocation). `out` must not alias g or y.
void project(const Eigen::Ref<const Eigen::VectorXd>& g,
             const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> out);

/// [x]_x of Zhao & Zelazo (1).
Eigen::Matrix3d skew(const Eigen::Vector3d& x);
/// Inverse of skew: the axial vector of the skew-symmetric part of W.
Eigen::Vector3d vee(const Eigen::Matrix3d& W);

/// SO(3) exponential exp([w]_x) by Rodrigues' formula, exact for any |w|.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w);
/// SO(3) logarithm: w with so3_exp(w) = R and |w| <= pi (stable near 0 and near pi).
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);

/// SO(2) exponential: rotation by angle theta.
Eigen::Matrix2d so2_exp(double theta);
/// SO(2) logarithm: the angle in (-pi, pi].
double so2_log(const Eigen::Matrix2d& R);

/// Dimension of the rotation generator of SO(d): 3 for d = 3, 1 for d = 2.
int twist_dimension(int d);
/// exp of the skew matrix with coordinates w (size twist_dimension(d)) for d in {2, 3}.
Eigen::MatrixXd rotation_exp(const Eigen::Ref<const Eigen::VectorXd>& w, int d);
/// rotation_exp(w, d) written into `out` (d x d; no allocation).
void rotation_exp(const Eigen::Ref<const Eigen::VectorXd>& w, int d,
                  Eigen::Ref<Eigen::MatrixXd> out);
/// Coordinates of the skew-symmetric part of W (d x d, d in {2, 3}).
Eigen::VectorXd skew_coordinates(const Eigen::Ref<const Eigen::MatrixXd>& W);
/// skew_coordinates(W) written into `out` (size twist_dimension(d); no allocation).
void skew_coordinates(const Eigen::Ref<const Eigen::MatrixXd>& W, Eigen::Ref<Eigen::VectorXd> out);

/// Quaternion (w, x, y, z), unit, with qw >= 0, of a rotation in SO(3).
Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d& R);
/// Rotation of a quaternion (w, x, y, z); it is normalised first and must be nonzero.
Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d& q_wxyz);
/// Embeds a planar rotation as a rotation about z (used in files and telemetry).
Eigen::Matrix3d lift_to_3d(const Eigen::Ref<const Eigen::MatrixXd>& R);
/// The planar rotation of a quaternion that is a rotation about z; throws InputError otherwise.
Eigen::Matrix2d planar_from_quaternion(const Eigen::Vector4d& q_wxyz, double tolerance = 1e-9);

/// Nearest rotation matrix (polar factor with det = +1) of a square matrix.
Eigen::MatrixXd nearest_rotation(const Eigen::Ref<const Eigen::MatrixXd>& A);

/// |A - B|_F.
double frobenius_distance(const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::MatrixXd>& B);

}  // namespace sextant
