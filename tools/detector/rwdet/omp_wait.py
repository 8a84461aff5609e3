"""How the OpenMP threads of a training run wait for each other, chosen before torch loads.

Spinning threads (OpenMP's default spins a while, then sleeps) are the fastest on cores of their
own: over the first 150 stride-8 steps on the 2 free cores here, 0.35-0.37 s per step always
spinning against 0.46-0.49 s always sleeping. When other jobs keep the cores busy, a spinning
thread takes the core from the thread doing the work, and sleeping threads
(OMP_WAIT_POLICY=PASSIVE) are the faster: 0.74 s against 1.01 s with OpenMP's default
(models/README.md, "Training"). So a run looks at how busy the CPUs are when it starts; an
OMP_WAIT_POLICY in the environment always wins.

Only `os` is imported here: the choice must be made before libgomp reads its environment.
"""
import os
import time


def busy_cpus(interval=0.5, stat="/proc/stat"):
    """CPUs' worth of work done by the machine over `interval` seconds (from /proc/stat), or
    None where the file cannot be read."""
    def sample():
        with open(stat) as f:
            fields = [int(v) for v in f.readline().split()[1:]]
        idle = fields[3] + (fields[4] if len(fields) > 4 else 0)  # idle + iowait
        return sum(fields[:8]), idle

    try:
        total0, idle0 = sample()
        time.sleep(interval)
        total1, idle1 = sample()
    except (OSError, ValueError, IndexError):
        return None
    if total1 <= total0:
        return None
    return (os.cpu_count() or 1) * (1 - (idle1 - idle0) / (total1 - total0))


def choose(threads, env=None, busy=None):
    """(policy, reason): "" leaves OpenMP's default (spin, then sleep); "PASSIVE" when fewer free
    CPUs than `threads` are left; the environment's value when it has one."""
    env = os.environ if env is None else env
    if "OMP_WAIT_POLICY" in env:
        return env["OMP_WAIT_POLICY"], "set in the environment"
    if busy is None:
        return "", "CPU load unknown"
    free = (os.cpu_count() or 1) - busy
    if free < threads - 0.25:
        return "PASSIVE", f"{busy:.1f} CPUs busy with other work, {free:.1f} free for {threads} threads"
    return "", f"{free:.1f} CPUs free for {threads} threads"


def apply(threads):
    """Sets OMP_WAIT_POLICY for this process where choose() asks for it; returns the log line."""
    policy, reason = choose(threads, busy=None if "OMP_WAIT_POLICY" in os.environ else busy_cpus())
    if policy:  # the environment's own value comes back unchanged
        os.environ["OMP_WAIT_POLICY"] = policy
    return f"OpenMP threads {'sleep' if policy.upper() == 'PASSIVE' else 'spin'} while they wait " \
           f"(OMP_WAIT_POLICY {policy or 'unset'}: {reason})"
