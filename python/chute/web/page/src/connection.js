// The page's WebSocket to the gateway, reopened by itself (after the
// gateway or the network went away) with a growing pause, at most 5 s.
export class Connection {
  constructor(url, { onOpen, onMessage, onState }) {
    this.url = url;
    this.onOpen = onOpen; this.onMessage = onMessage; this.onState = onState;
    this.pause = 250;
    this.downSince = null;   // when the connection was lost (ms), for the gap note
    this.open();
  }

  open() {
    this.onState('connecting', this.downSince);
    const ws = new WebSocket(this.url);
    this.ws = ws;
    ws.onopen = () => {
      this.pause = 250;
      const down = this.downSince;
      this.downSince = null;
      this.onState('connected', down);
      this.onOpen(down);
    };
    ws.onmessage = (event) => {
      let message;
      try { message = JSON.parse(event.data); } catch { return; }
      this.onMessage(message);
    };
    ws.onclose = () => {
      if (this.downSince === null) this.downSince = Date.now();
      this.onState('disconnected', this.downSince);
      setTimeout(() => this.open(), this.pause);
      this.pause = Math.min(5000, this.pause * 2);
    };
  }

  send(message) {
    if (this.ws && this.ws.readyState === WebSocket.OPEN) this.ws.send(JSON.stringify(message));
  }
}
