// Numbers as the page writes them: a few significant digits without
// trailing zeros, exponents only for the very large and the very small
// (a thin pile's v_x is 1e-3, a long run's step 1e6).
export function formatNumber(x, digits = 3) {
  if (x === null || x === undefined || Number.isNaN(x)) return '-';
  const a = Math.abs(x);
  if (a !== 0 && (a >= 1e6 || a < 1e-3)) return x.toExponential(Math.max(0, digits - 1));
  return String(Number(x.toPrecision(digits)));
}

// An axis's tick labels: as many digits as the ticks' spacing needs.
export function tickLabels(u, splits) {
  const finite = splits.filter((s) => s !== null && Number.isFinite(s));
  const step = finite.length > 1 ? Math.abs(finite[1] - finite[0]) : 0;
  const big = Math.max(...finite.map(Math.abs), 0);
  if (big !== 0 && (big >= 1e6 || big < 1e-2)) {
    return splits.map((s) => (s === null ? '' : s === 0 ? '0' : s.toExponential(1).replace('.0e', 'e')));
  }
  const decimals = step > 0 ? Math.max(0, Math.min(6, -Math.floor(Math.log10(step) + 1e-9))) : 0;
  return splits.map((s) => (s === null ? '' : s.toFixed(decimals)));
}
