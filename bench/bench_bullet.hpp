#pragma once
/// @file bench_bullet.hpp
/// Bullet soft-body headers for the peer comparison of bench_step.cpp, as a system header so that
/// Bullet's own warnings do not fail the -Wall -Wextra -Werror build (include only when
/// __has_include(<BulletSoftBody/btSoftBody.h>)).
#pragma GCC system_header

#include <BulletSoftBody/btDefaultSoftBodySolver.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>
