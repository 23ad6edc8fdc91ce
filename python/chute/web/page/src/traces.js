// A run's trace samples as columns for the plots, bounded: the gateway's
// history when the page joins, then the live samples, in time order.
export const MAX_SAMPLES = 4000;

export class TraceSeries {
  constructor() { this.clear(); }

  clear() {
    this.t = []; this.ke = []; this.vx = []; this.tilt = []; this.lastStep = -Infinity;
  }

  // [time, step, seq, ke, vx, tilt] rows (the gateway's history); rows at or
  // before the newest step held are dropped (a reconnect sends them again).
  addRows(rows) {
    for (const [t, step, , ke, vx, tilt] of rows) this.add(t, step, ke, vx, tilt);
  }

  add(t, step, ke, vx, tilt) {
    if (step <= this.lastStep) return;
    this.lastStep = step;
    this.t.push(t); this.ke.push(ke); this.vx.push(vx); this.tilt.push(tilt);
    if (this.t.length > MAX_SAMPLES) {
      const cut = this.t.length - MAX_SAMPLES;
      for (const a of [this.t, this.ke, this.vx, this.tilt]) a.splice(0, cut);
    }
  }

  columns() { return { t: this.t, ke: this.ke, vx: this.vx, tilt: this.tilt }; }
}
