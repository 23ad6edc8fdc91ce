// The run's controls: each posts one command to the gateway and shows the
// service's reply, a refusal with its field and reason. Stop asks once
// more in the page itself (no blocking dialog): a second click within 5 s.
export function wireControls({ token, currentRun, show }) {
  const post = async (command, extra = {}) => {
    const run = currentRun();
    if (!run) return;
    show('sending...', 'pending');
    try {
      const response = await fetch('/api/command', {
        method: 'POST', headers: { 'Content-Type': 'application/json', 'X-Chute-Token': token },
        body: JSON.stringify({ run, command, ...extra }),
      });
      const reply = await response.json().catch(() => ({ ok: false, reason: `HTTP ${response.status}` }));
      if (reply.ok) {
        const step = reply.effective_step;
        show(`${command}: ok${step === undefined || step === null ? '' : `, applies after step ${step}`}`, 'ok');
      } else {
        show(`${command} refused: ${reply.field ? `${reply.field}: ` : ''}${reply.reason}`, 'refused');
      }
    } catch (e) {
      show(`${command}: no answer from the gateway (${e.message})`, 'refused');
    }
  };

  document.getElementById('controls').addEventListener('submit', (event) => {
    event.preventDefault();
    const tilt = Number(document.getElementById('tilt').value);
    const rateText = document.getElementById('rate').value.trim();
    post('tilt', rateText === '' ? { tilt_deg: tilt } : { tilt_deg: tilt, rate: Number(rateText) });
  });
  for (const name of ['pause', 'resume', 'checkpoint']) {
    document.getElementById(name).addEventListener('click', () => post(name));
  }
  const stop = document.getElementById('stop');
  let armed = null;
  stop.addEventListener('click', () => {
    if (armed) {
      clearTimeout(armed);
      armed = null;
      stop.textContent = 'Stop';
      post('stop');
      return;
    }
    stop.textContent = 'Confirm stop';
    armed = setTimeout(() => { armed = null; stop.textContent = 'Stop'; }, 5000);
  });
}
