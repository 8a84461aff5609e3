"""Runs `roadwork-sim render-dataset` jobs, several at once: the simulator renders on one core, so
two renders side by side take about half the time of one after the other on two cores.

A job whose folder already holds a dataset.yaml is reused, not rendered again (the simulator
writes that file last, so a render cut short is redone). Each render's output is streamed with the
folder's name in front, so interleaved lines still say which set they belong to."""
import os
import subprocess
import threading
from concurrent.futures import ThreadPoolExecutor


class RenderError(SystemExit):
    """A render that failed: the tools exit with its message (SystemExit), the tests catch it."""


class RenderQueue:
    def __init__(self, sim, workers, log):
        self.sim, self.workers, self.log = sim, max(1, int(workers)), log
        self.jobs = []
        self._print = threading.Lock()

    def add(self, out, args):
        """Queues a render of `args` (render-dataset arguments) into out; -> out."""
        if os.path.exists(os.path.join(out, "dataset.yaml")):
            self.log(f"reusing rendered set {out}")
        elif all(out != o for o, _ in self.jobs):
            self.jobs.append((out, list(args)))
        return out

    def run(self):
        """Renders every queued job, `workers` at a time; raises RenderError naming each failed set
        once the others have finished."""
        jobs, self.jobs = self.jobs, []
        if not jobs:
            return
        with ThreadPoolExecutor(min(self.workers, len(jobs))) as pool:
            failed = [f for f in pool.map(lambda job: self._render(*job), jobs) if f]
        if failed:
            raise RenderError("render-dataset failed: " + "; ".join(failed))

    def _render(self, out, args):
        cmd = [self.sim, "render-dataset", "--out", out] + args
        tag = os.path.basename(os.path.normpath(out))
        with self._print:
            self.log("rendering: " + " ".join(cmd))
        last = []
        try:
            with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as proc:
                for line in proc.stdout:
                    line = line.rstrip("\n")
                    last = (last + [line])[-5:]
                    with self._print:
                        print(f"  [{tag}] {line}", flush=True)
        except OSError as e:
            return f"{out}: cannot run {self.sim}: {e}"
        if proc.returncode != 0:
            return f"{out} (exit status {proc.returncode}): " + " | ".join(last)
        return None
