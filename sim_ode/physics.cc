#include "sim_ode/physics.h"

#include <cmath>
#include <limits>

#include "sim_ode/p2at.h"

namespace dbhg::sim {
namespace {

constexpr double kWheelMu = 0.9;    // rubber tyre on a hard floor
constexpr double kChassisMu = 0.3;  // plastic bumper against a wall
constexpr double kBodyZ = p2at::kChassisBottomM + p2at::kChassisHeightM / 2;

// Force-dependent slip [m/s per N], the same along and across the wheel. With it a skid-steer
// turn settles where the wheels' longitudinal and lateral slip balance, which puts the effective
// track near b + a^2/b = 0.575 m (a, b: half axle separation and half track), against ARIA's
// calibrated 0.588 m; see docs/SIMULATOR.md. Without it ODE's friction pyramid turns the robot
// like a differential drive.
constexpr double kWheelSlip = 0.01;

struct RayContext {
  dGeomID ray = nullptr;
  double best = std::numeric_limits<double>::infinity();
  double cos_incidence = 1.0;
  double dir_x = 1.0;
  double dir_y = 0.0;
};

void SetYaw(dGeomID geom, double yaw) {
  dMatrix3 r;
  dRFromAxisAndAngle(r, 0, 0, 1, yaw);
  dGeomSetRotation(geom, r);
}

}  // namespace

Physics::Physics(const WorldSpec& world) {
  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0, 0, -9.81);
  dWorldSetERP(world_, 0.2);
  dWorldSetCFM(world_, 1e-5);
  dWorldSetQuickStepNumIterations(world_, 20);
  dWorldSetContactSurfaceLayer(world_, 0.001);
  dWorldSetContactMaxCorrectingVel(world_, 0.5);
  dWorldSetAutoDisableFlag(world_, 0);

  static_space_ = dHashSpaceCreate(nullptr);
  dHashSpaceSetLevels(static_space_, -2, 4);
  contact_group_ = dJointGroupCreate(0);
  floor_ = dCreatePlane(nullptr, 0, 0, 1, 0);
  ray_ = dCreateRay(nullptr, 1.0);

  for (const WallSpec& w : world.walls) {
    const double dx = w.to.x - w.from.x;
    const double dy = w.to.y - w.from.y;
    const double len = std::hypot(dx, dy) + w.thickness_m;  // closes the corners
    dGeomID g = dCreateBox(static_space_, len, w.thickness_m, w.height_m);
    dGeomSetPosition(g, (w.from.x + w.to.x) / 2, (w.from.y + w.to.y) / 2, w.height_m / 2);
    SetYaw(g, std::atan2(dy, dx));
    ++static_count_;
  }
  for (const BoxSpec& b : world.boxes) {
    dGeomID g = dCreateBox(static_space_, b.size_x_m, b.size_y_m, b.height_m);
    dGeomSetPosition(g, b.center.x, b.center.y, b.height_m / 2);
    SetYaw(g, b.yaw_rad);
    ++static_count_;
  }
  for (const CylinderSpec& c : world.cylinders) {
    dGeomID g = dCreateCylinder(static_space_, c.radius_m, c.height_m);
    dGeomSetPosition(g, c.center.x, c.center.y, c.height_m / 2);
    ++static_count_;
  }

  // Robot at the start pose.
  const double th = world.start.theta_rad;
  const double c = std::cos(th);
  const double s = std::sin(th);
  dMatrix3 rot;
  dRFromAxisAndAngle(rot, 0, 0, 1, th);

  chassis_ = dBodyCreate(world_);
  dMass m;
  dMassSetBoxTotal(&m, p2at::kMassKg - 4 * p2at::kWheelMassKg, p2at::kLengthM, p2at::kWidthM,
                   p2at::kChassisHeightM);
  dBodySetMass(chassis_, &m);
  dBodySetPosition(chassis_, world.start.x_m, world.start.y_m, kBodyZ);
  dBodySetRotation(chassis_, rot);
  chassis_geom_ = dCreateBox(nullptr, p2at::kLengthM, p2at::kWidthM, p2at::kChassisHeightM);
  dGeomSetBody(chassis_geom_, chassis_);

  const std::array<double, 4> wx = {p2at::kAxleHalfSeparationM, -p2at::kAxleHalfSeparationM,
                                    p2at::kAxleHalfSeparationM, -p2at::kAxleHalfSeparationM};
  const std::array<double, 4> wy = {p2at::kTrackHalfM, p2at::kTrackHalfM, -p2at::kTrackHalfM,
                                    -p2at::kTrackHalfM};
  for (int i = 0; i < 4; ++i) {
    const double px = world.start.x_m + c * wx[i] - s * wy[i];
    const double py = world.start.y_m + s * wx[i] + c * wy[i];
    wheels_[i] = dBodyCreate(world_);
    dMass wm;
    dMassSetSphereTotal(&wm, p2at::kWheelMassKg, p2at::kWheelRadiusM);
    dBodySetMass(wheels_[i], &wm);
    dBodySetPosition(wheels_[i], px, py, p2at::kWheelRadiusM);
    dBodySetRotation(wheels_[i], rot);
    wheel_geoms_[i] = dCreateSphere(nullptr, p2at::kWheelRadiusM);
    dGeomSetBody(wheel_geoms_[i], wheels_[i]);
    hinges_[i] = dJointCreateHinge(world_, nullptr);
    dJointAttach(hinges_[i], wheels_[i], chassis_);
    dJointSetHingeAnchor(hinges_[i], px, py, p2at::kWheelRadiusM);
    dJointSetHingeAxis(hinges_[i], -s, c, 0);  // robot +y: positive rate drives forward
    dJointSetHingeParam(hinges_[i], dParamFMax, 0.3);
    dJointSetHingeParam(hinges_[i], dParamVel, 0.0);
  }
}

Physics::~Physics() {
  dJointGroupDestroy(contact_group_);
  for (dGeomID g : wheel_geoms_) dGeomDestroy(g);
  dGeomDestroy(chassis_geom_);
  dGeomDestroy(floor_);
  dGeomDestroy(ray_);
  dSpaceDestroy(static_space_);  // destroys the static geoms it holds
  dWorldDestroy(world_);
}

void Physics::SetWheelTargets(double left_rad_s, double right_rad_s, double max_torque_nm) {
  for (int i = 0; i < 4; ++i) {
    dJointSetHingeParam(hinges_[i], dParamVel, i < 2 ? left_rad_s : right_rad_s);
    dJointSetHingeParam(hinges_[i], dParamFMax, max_torque_nm);
  }
}

void Physics::Step(double dt_s) {
  contacts_.count = 0;
  const dReal* r = dBodyGetRotation(chassis_);
  for (int i = 0; i < 4; ++i) {
    dContact contact{};
    if (dCollide(wheel_geoms_[i], floor_, 1, &contact.geom, sizeof(dContact)) <= 0) continue;
    // The friction pyramid is aligned with the wheel: rolling along the chassis x axis.
    contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM | dContactFDir1 |
                           dContactSlip1 | dContactSlip2;
    contact.surface.mu = kWheelMu;
    contact.surface.slip1 = kWheelSlip;
    contact.surface.slip2 = kWheelSlip;
    contact.surface.soft_erp = 0.5;
    contact.surface.soft_cfm = 1e-4;
    contact.fdir1[0] = r[0];
    contact.fdir1[1] = r[4];
    contact.fdir1[2] = 0;
    dJointID j = dJointCreateContact(world_, contact_group_, &contact);
    dJointAttach(j, wheels_[i], nullptr);
  }
  dSpaceCollide2(chassis_geom_, reinterpret_cast<dGeomID>(static_space_), this,
                 &Physics::NearCallback);
  // QuickStep reorders constraints with ODE's global random source: keep a stream per world so
  // that two simulators in one process, or one run and the next, step identically.
  dRandSetSeed(rand_seed_);
  dWorldQuickStep(world_, dt_s);
  rand_seed_ = dRandGetSeed();
  dJointGroupEmpty(contact_group_);
}

void Physics::NearCallback(void* data, dGeomID o1, dGeomID o2) {
  auto* self = static_cast<Physics*>(data);
  dGeomID other = o1 == self->chassis_geom_ ? o2 : o1;
  std::array<dContact, 8> contacts{};
  const int n = dCollide(self->chassis_geom_, other, static_cast<int>(contacts.size()),
                         &contacts[0].geom, sizeof(dContact));
  const dReal* p = dBodyGetPosition(self->chassis_);
  const dReal* r = dBodyGetRotation(self->chassis_);
  for (int i = 0; i < n; ++i) {
    dContact& c = contacts[i];
    c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c.surface.mu = kChassisMu;
    c.surface.soft_erp = 0.3;
    c.surface.soft_cfm = 1e-4;
    dJointID j = dJointCreateContact(self->world_, self->contact_group_, &c);
    dJointAttach(j, self->chassis_, nullptr);
    ChassisContacts& cc = self->contacts_;
    if (cc.count < ChassisContacts::kMax) {
      const double dx = c.geom.pos[0] - p[0];
      const double dy = c.geom.pos[1] - p[1];
      // Robot frame: x along the chassis x axis (r[0], r[4]), y along (r[1], r[5]).
      cc.points_robot[cc.count++] = Vec2{dx * r[0] + dy * r[4], dx * r[1] + dy * r[5]};
    }
  }
}

void Physics::RayCallback(void* data, dGeomID o1, dGeomID o2) {
  auto* ctx = static_cast<RayContext*>(data);
  dGeomID other = o1 == ctx->ray ? o2 : o1;
  dContactGeom c{};
  if (dCollide(ctx->ray, other, 1, &c, sizeof(dContactGeom)) <= 0) return;
  if (c.depth < ctx->best) {
    ctx->best = c.depth;
    ctx->cos_incidence = std::fabs(c.normal[0] * ctx->dir_x + c.normal[1] * ctx->dir_y);
  }
}

RayHit Physics::CastRay(double x_m, double y_m, double z_m, double yaw_rad, double max_m) const {
  RayContext ctx;
  ctx.ray = ray_;
  ctx.dir_x = std::cos(yaw_rad);
  ctx.dir_y = std::sin(yaw_rad);
  dGeomRaySetLength(ray_, max_m);
  dGeomRaySet(ray_, x_m, y_m, z_m, ctx.dir_x, ctx.dir_y, 0.0);
  dSpaceCollide2(ray_, reinterpret_cast<dGeomID>(static_space_), &ctx, &Physics::RayCallback);
  RayHit hit;
  if (ctx.best <= max_m) {
    hit.hit = true;
    hit.distance_m = ctx.best;
    hit.cos_incidence = ctx.cos_incidence;
  }
  return hit;
}

Pose2 Physics::pose() const {
  const dReal* p = dBodyGetPosition(chassis_);
  const dReal* r = dBodyGetRotation(chassis_);
  return Pose2{p[0], p[1], std::atan2(r[4], r[0])};
}

double Physics::forward_velocity_m_s() const {
  const dReal* v = dBodyGetLinearVel(chassis_);
  const dReal* r = dBodyGetRotation(chassis_);
  return v[0] * r[0] + v[1] * r[4];
}

double Physics::yaw_rate_rad_s() const { return dBodyGetAngularVel(chassis_)[2]; }

std::array<double, 4> Physics::wheel_rates_rad_s() const {
  std::array<double, 4> rates{};
  for (int i = 0; i < 4; ++i) rates[i] = dJointGetHingeAngleRate(hinges_[i]);
  return rates;
}

}  // namespace dbhg::sim
