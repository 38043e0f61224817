// Course frame -> three.js frame, and a boat's attitude as a quaternion.
//
// This file mirrors layline.frames.yup_attitude_quaternion / enu_to_yup exactly; the browser
// test compares the two. Course frame: ENU, x east, y north, z up (metres). three.js is Y-up, so a
// course point (x, y, z) is drawn at (x, z, -y). A boat's own axes in three.js at zero heading and
// heel: bow along -Z (north), starboard along +X (east), mast along +Y.
//
//   q = qY(-heading) * qZ(-heel)
//
// heading: compass, clockwise from north (a rotation about +Y by -heading);
// heel: + when the starboard side goes down (a roll about the boat's own fore-aft axis, applied
// in the boat frame after the heading).

export function enuToThree(x, y, z = 0) {
  return [x, z, -y];
}

export function threeToEnu(px, py, pz) {
  return [px, -pz, py];
}

/** Quaternion [x, y, z, w] of a boat at heading and heel (radians). */
export function orientationQuaternion(headingRad, heelRad) {
  const a = -0.5 * headingRad;
  const b = -0.5 * heelRad;
  const s1 = Math.sin(a);
  const c1 = Math.cos(a);
  const s2 = Math.sin(b);
  const c2 = Math.cos(b);
  return [s1 * s2, s1 * c2, c1 * s2, c1 * c2];
}

function rotate(q, v) {
  // v' = q v q*, written out (q = [x, y, z, w]).
  const [qx, qy, qz, qw] = q;
  const [vx, vy, vz] = v;
  const tx = 2 * (qy * vz - qz * vy);
  const ty = 2 * (qz * vx - qx * vz);
  const tz = 2 * (qx * vy - qy * vx);
  return [
    vx + qw * tx + (qy * tz - qz * ty),
    vy + qw * ty + (qz * tx - qx * tz),
    vz + qw * tz + (qx * ty - qy * tx),
  ];
}

/** Heading and heel (degrees) read back from a quaternion, the inverse of orientationQuaternion. */
export function attitudeFromQuaternion(q) {
  const bow = rotate(q, [0, 0, -1]);
  const stbd = rotate(q, [1, 0, 0]);
  const east = bow[0];
  const north = -bow[2];
  let heading = (Math.atan2(east, north) * 180) / Math.PI;
  if (heading < 0) heading += 360;
  const heel = (Math.asin(Math.max(-1, Math.min(1, -stbd[1]))) * 180) / Math.PI;
  return { heading_deg: heading, heel_deg: heel };
}
