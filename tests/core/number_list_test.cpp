#include "graspmap/core/number_list.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "graspmap/core/error.hpp"
#include "eigen_testing.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

TEST(NumberList, ReadsExactlyTheGivenCountOfNumbers) {
  EXPECT_EQ(parseNumberList("1,-2.5,3e-3", "--v", 3, "three"), (std::vector<double>{1, -2.5, 3e-3}));
  EXPECT_EQ(parseNumberList(" 1 , 2\t", "--v", 2, "two"), (std::vector<double>{1, 2}));  // blanks around items
  EXPECT_EQ(parseNumberList("0.1", "--v", 1, "one"), (std::vector<double>{0.1}));
  EXPECT_THROW_MSG((void)parseNumberList("1,2", "--v", 3, "expected three"), InputError, "--v = '1,2': expected three");
  EXPECT_THROW_MSG((void)parseNumberList("1,2,3,4", "--v", 3, "expected three"), InputError, "expected three");
}

TEST(NumberList, RefusesTrailingCharactersAndEmptyItems) {
  EXPECT_THROW_MSG((void)parseNumberList("0.3x,0,0", "--v", 3, "e"), InputError, "--v = '0.3x,0,0': '0.3x' is not a number");
  EXPECT_THROW_MSG((void)parseNumberList("0,0,1 2", "--v", 3, "e"), InputError, "'1 2' is not a number");
  EXPECT_THROW_MSG((void)parseNumberList("0,,1", "--v", 3, "e"), InputError, "'' is not a number");
  EXPECT_THROW_MSG((void)parseNumberList("0,0,1,", "--v", 3, "e"), InputError, "'' is not a number");
  EXPECT_THROW_MSG((void)parseNumberList("", "--v", 3, "e"), InputError, "'' is not a number");
  EXPECT_THROW_MSG((void)parseNumberList("a,b,c", "--v", 3, "e"), InputError, "'a' is not a number");
  EXPECT_THROW_MSG((void)parseNumberList("1e999,0,0", "--v", 3, "e"), InputError, "'1e999' is not a number");
}

TEST(NumberList, RefusesValuesThatAreNotFinite) {
  EXPECT_THROW_MSG((void)parseNumberList("0,0,nan", "--v", 3, "e"), InputError, "--v = '0,0,nan': values must be finite");
  EXPECT_THROW_MSG((void)parseNumberList("inf,0,0", "--v", 3, "e"), InputError, "values must be finite");
}

// A subnormal is a number (stod called 1e-320 "not a number": ERANGE on underflow).
TEST(NumberList, SubnormalsAreNumbers) {
  const std::vector<double> v = parseNumberList("1e-320,-4.9e-324,0", "--point", 3, "e");
  EXPECT_EQ(v[0], 1e-320);
  EXPECT_GT(v[0], 0.0);
  EXPECT_EQ(v[1], -4.9e-324);
  EXPECT_THROW_MSG((void)parseNumberList("1e309,0,0", "--point", 3, "e"), InputError,
                   "'1e309' is not a number (beyond the range of a double)");
}

TEST(NumberList, Vec3ReadsXYZ) {
  EXPECT_EIGEN_NEAR(parseVec3("0,0,-1", "--gravity"), Eigen::Vector3d(0, 0, -1), 0.0);
  EXPECT_THROW_MSG((void)parseVec3("0,0", "--gravity"), InputError,
                   "--gravity = '0,0': expected three comma-separated numbers x,y,z");
}

TEST(NumberList, UnitQuaternionIsNormalisedWithinTheTolerance) {
  const Eigen::Quaterniond q = parseUnitQuaternion("1.0005,0,0,0", "--orientation");
  EXPECT_DOUBLE_EQ(q.norm(), 1.0);
  EXPECT_EQ(q.w(), 1.0);
  EXPECT_THROW_MSG((void)parseUnitQuaternion("1,1,0,0", "--orientation"), InputError,
                   "--orientation = '1,1,0,0': not a unit quaternion (norm 1.4142135623730951)");
  EXPECT_THROW_MSG((void)parseUnitQuaternion("1,0,0", "--orientation"), InputError, "expected four numbers qw,qx,qy,qz");
}

TEST(NumberList, PoseIsTranslationThenQuaternion) {
  const Eigen::Isometry3d T = parsePose("0.1,0.2,0.3,0,0,0,2", "--pose");  // 180 deg about z, normalised
  EXPECT_EIGEN_NEAR(T.translation(), Eigen::Vector3d(0.1, 0.2, 0.3), 0.0);
  EXPECT_EIGEN_NEAR(T.linear() * Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), 1e-15);
  EXPECT_THROW_MSG((void)parsePose("0,0,0,0,0,0,0", "--pose"), InputError, "--pose = '0,0,0,0,0,0,0': the quaternion is zero");
  EXPECT_THROW_MSG((void)parsePose("0.3x,0,0,1,0,0,0", "--pose"), InputError, "'0.3x' is not a number");
  EXPECT_THROW_MSG((void)parsePose("0,0,0,1,0,0", "--pose"), InputError, "expected x,y,z,qw,qx,qy,qz");
}
