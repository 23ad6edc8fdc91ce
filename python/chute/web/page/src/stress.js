// -sigma_xz / sigma_zz of each bin, from the whole stress (kinetic plus
// contact, summed by the gateway), null where sigma_zz <= 0 (above the
// pile): the definition of chute.analysis.profiles.stress_ratio and
// frame_stress_ratio, which the browser test checks this against.
export function stressRatio(sxz, szz) {
  return sxz.map((xz, i) => {
    const zz = szz[i];
    return xz === null || zz === null || !(zz > 0) ? null : -xz / zz;
  });
}
