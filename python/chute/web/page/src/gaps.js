// What a page missed of a run's stream, from the sequence numbers that
// chuted gives each run's messages of each kind (StreamHeader: from 1 per
// server process; server_instance changes when chuted restarts). The
// gateway drops to the latest message for a page that lags, and a page
// that reconnects missed what came meanwhile: both show here as gaps.
export class GapCounter {
  constructor() {
    this.last = new Map();   // kind -> {instance, seq}
    this.missed = new Map(); // kind -> messages missed
    this.instances = [];     // the server instances seen, in order: one restart each after the first
  }

  get restarts() {
    return Math.max(0, this.instances.length - 1);
  }

  // True for a message to take; false for one already seen.
  take(kind, instance, seq) {
    const last = this.last.get(kind);
    const sameProcess = last && last.instance === instance;
    if (sameProcess && seq <= last.seq) return false;
    // One restart of chuted changes the instance of every kind: counted
    // once; a new process numbers from 1, so nothing across it counts as missed.
    if (!this.instances.includes(instance)) this.instances.push(instance);
    if (sameProcess && seq > last.seq + 1) this.missed.set(kind, (this.missed.get(kind) || 0) + seq - last.seq - 1);
    this.last.set(kind, { instance, seq });
    return true;
  }

  summary() {
    const parts = [...this.missed].filter(([, n]) => n > 0).map(([kind, n]) => `${n} ${kind}`);
    if (this.restarts) parts.push(`chuted restarted ${this.restarts}x`);
    return parts.length ? `missed: ${parts.join(', ')}` : '';
  }
}
