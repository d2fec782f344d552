"""Keep a fixed random sample of a cosmic-ray session's pending mutants; mark the others skipped.

Usage: mutation_sample.py SESSION.sqlite N [SEED]. The sample is drawn with random.Random(SEED) from the
pending mutants ordered by what they mutate (operator, occurrence, position), not by job id: cosmic-ray's job
ids are random per `init`, so ordering by them gave another sample each time a session was created. The
same module source and seed give the same mutants. N = 0 keeps them all. Used by
scripts/mutation.sh to bound the run (docs/testing.md); the score of a sample estimates the module's score.
"""
import random
import sys

from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import WorkerOutcome, WorkResult


def _key(item):
    """What a work item mutates, in a form that sorts the same in every session of the same source."""
    return tuple((str(m.module_path), m.operator_name, m.occurrence, tuple(m.start_pos), tuple(m.end_pos))
                 for m in item.mutations)


def main(argv):
    session, n = argv[1], int(argv[2])
    seed = int(argv[3]) if len(argv) > 3 else 17
    with use_db(session, WorkDB.Mode.open) as db:
        pending = sorted((_key(item), item.job_id) for item in db.pending_work_items)
        if n <= 0 or n >= len(pending):
            print(f"{session}: all {len(pending)} pending mutants kept")
            return 0
        keep = {job_id for _, job_id in random.Random(seed).sample(pending, n)}
        for _, job_id in pending:
            if job_id not in keep:
                db.set_result(job_id, WorkResult(worker_outcome=WorkerOutcome.SKIPPED, output="not in the sample"))
        print(f"{session}: {n} of {len(pending)} pending mutants kept (seed {seed})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
