"""Parameter sweeps of any scene on a ``dask.distributed`` cluster.

A sweep runs one scene many times, each *member* with its own overrides of
the scene's keys: the Cartesian product of values per key
(``{"uplift.rate": [1e-3, 2e-3], "hillslope.linear_diffusivity": [0.01, 0.05]}``
makes four members) or an explicit list of members (one mapping of overrides
each). Every member is a normal scene run (:func:`litholab.scenes.run_scene`)
in its own folder, with its own NetCDF file and its own seed, executed as one
task on a dask cluster: a :class:`distributed.LocalCluster` by default, or any
running scheduler given by its address. ``litholab sweep`` is the command
line of :func:`run`. ``out`` must be a folder that the client and every
worker see (a shared file system on a cluster).

Layout of the output folder ``out``::

    out/members/<key>/<name>.nc     the member's run (and its other files, its manifest <name>.run.json)
    out/members/<key>/member.json   the member's record: overrides, seeds, status, error, wall time, summary
    out/summary.nc                  one Dataset over all members

The package, one concern a module (lower first):

* :mod:`~litholab.sweep.overrides`: ``--set`` and ``--list``, dotted scene
  keys, TOML values, setting them in a scene;
* :mod:`~litholab.sweep.members`: the members, their folder keys and seeds
  (registry family ``sweep_seed``);
* :mod:`~litholab.sweep.records`: a member's folder and record on disk, and
  when a member is complete;
* :mod:`~litholab.sweep.execution`: the dask cluster, one member's task,
  locks of dead workers, retries and resume from a member's checkpoint;
* :mod:`~litholab.sweep.summary`: ``summary.nc`` over the swept dimensions,
  from the per-run summaries the scene kinds declare
  (:mod:`litholab.scenes.summary`);
* :mod:`~litholab.sweep.driver`: :func:`run`, the sweep as a whole.

The sweep depends on the scenes layer (the kinds, their protocol
:class:`litholab.scenes.kinds.SceneKind`, their summaries), never the other
way.
"""

from litholab.sweep.driver import run
from litholab.sweep.execution import WORKER_ENV, local_cluster, run_member
from litholab.sweep.members import SEED_MODES, Member, member_key, member_scenes, seed_keys
from litholab.sweep.overrides import apply_overrides, check_key, parse_set, parse_value, read_list, split_values
from litholab.sweep.records import MEMBERS, RECORD, member_complete, run_complete
from litholab.sweep.summary import SUMMARY, build_summary, write_summary

__all__ = ["MEMBERS", "RECORD", "SEED_MODES", "SUMMARY", "WORKER_ENV", "Member", "apply_overrides", "build_summary",
           "check_key", "local_cluster", "member_complete", "member_key", "member_scenes", "parse_set",
           "parse_value", "read_list", "run", "run_complete", "run_member", "seed_keys", "split_values",
           "write_summary"]
