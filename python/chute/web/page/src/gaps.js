// What a page missed of a run's stream, from the sequence numbers that
// chuted gives each run's messages of each kind (StreamHeader: from 1 per
// server process; server_instance changes when chuted restarts). The
// gateway drops to the latest message for a page that lags, and a page
// that reconnects missed what came meanwhile: both show here as gaps.
export class GapCounter {
  constructor() {
    this.last = new Map();   // kind -> {instance, seq}
    this.missed = new Map(); // kind -> messages missed
    this.restarts = 0;
  }

  // True for a message to take; false for one already seen.
  take(kind, instance, seq) {
    const last = this.last.get(kind);
    if (last && last.instance === instance && seq <= last.seq) return false;
    if (last && last.instance !== instance) this.restarts += 1;
    else if (last && seq > last.seq + 1) this.missed.set(kind, (this.missed.get(kind) || 0) + seq - last.seq - 1);
    this.last.set(kind, { instance, seq });
    return true;
  }

  summary() {
    const parts = [...this.missed].filter(([, n]) => n > 0).map(([kind, n]) => `${n} ${kind}`);
    if (this.restarts) parts.push(`chuted restarted ${this.restarts}x`);
    return parts.length ? `missed: ${parts.join(', ')}` : '';
  }
}
