#!/usr/bin/env python3
"""Makespan of a figure sweep on K workers, simulated from measured per-point CPU times.

    python3 bench/schedule_model.py COSTS_FILE [--fsync-ms F] [--workers K]

COSTS_FILE is written by `roasweep_figure CONFIG --costs FILE` (one line per point: index,
CPU seconds, ...). The model replays engine/scheduler.h's dynamic schedule (chunk 1) with
each point taking its measured CPU time, and a journal record of F ms (fdatasync) per point:

  blocking  done() in a critical section on the worker that ran the job (the
            `blockingdone` variant of roasweep_figure): a worker that finishes while another journals waits;
  queued    the worker queues its result and takes the next job; the worker that finds no
            done() running journals what is queued (the scheduler now).

each in the file order and in cost order (longest first, cost_order). Printed: the
speedup T(1 worker) / T(K workers). It is a model of the schedule alone: it leaves out
what the machine adds (other tenants, two threads sharing a core's caches).
"""
import argparse
import heapq


def simulate(costs, order, workers, fsync, queued):
    events = [(0.0, w, "free") for w in range(workers)]  # (time, worker, what)
    heapq.heapify(events)
    nxt = 0
    lock_owner = None
    lock_free_at = 0.0  # blocking model
    pending = 0         # queued model: results waiting for done()
    end = 0.0
    while events:
        t, w, what = heapq.heappop(events)
        end = max(end, t)
        if what == "finish":
            if queued:
                pending += 1
                if lock_owner is None:
                    lock_owner = w
                    pending -= 1
                    heapq.heappush(events, (t + fsync, w, "drained"))
                    continue
                what = "free"
            else:
                start = max(t, lock_free_at)
                lock_free_at = start + fsync
                heapq.heappush(events, (lock_free_at, w, "free"))
                continue
        if what == "drained":
            if pending > 0:
                pending -= 1
                heapq.heappush(events, (t + fsync, w, "drained"))
                continue
            lock_owner = None
            what = "free"
        if what == "free" and nxt < len(order):
            i = order[nxt]
            nxt += 1
            heapq.heappush(events, (t + costs[i], w, "finish"))
    return end


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("costs")
    ap.add_argument("--fsync-ms", type=float, default=4.0)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    costs = [float(l.split()[1]) for l in open(a.costs) if l.strip() and not l.startswith("#")]
    n, f = len(costs), a.fsync_ms * 1e-3
    t1 = sum(costs) + n * f
    orders = {"file order": list(range(n)),
              "cost order": sorted(range(n), key=lambda i: (-costs[i], i))}
    print(f"{n} points, {sum(costs):.2f} s CPU, journal {a.fsync_ms:g} ms per point; "
          f"1 worker: {t1:.2f} s")
    for name, order in orders.items():
        for queued in (False, True):
            tk = simulate(costs, order, a.workers, f, queued)
            print(f"  {name:10s} {'queued' if queued else 'blocking':8s} done(): "
                  f"{a.workers} workers {tk:.2f} s, speedup {t1 / tk:.3f}")


if __name__ == "__main__":
    main()
