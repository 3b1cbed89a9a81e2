"""walk3lp web app (viser) and command line.

Modules, one concept each:

- ``app.settings``: what a person can set (ranges, units, defaults) -> ``GaitParameters``;
- ``app.feasible``: nearest feasible settings, with the reason when a request is clamped;
- ``app.loop``: ``WalkLoop``, the one owner of the walker (requests in, frames out);
- ``app.readouts``: measured speed, step length / width, cost of transport, ...;
- ``app.skeleton``: the pose of a snapshot (``character.pose`` or a stick figure);
- ``app.scene``: ground, skeleton meshes, 3LP overlay, push arrow, footprints;
- ``app.plots``: live uPlot charts; ``app.crowd``: the batched-mesh crowd;
- ``app.gui``: the Walk tab; ``app.server``: ``App`` (server + paced display loop);
- ``app.export``: glTF (.glb) clips and standalone HTML replays;
- ``app.cli``: ``walk3lp`` / ``python -m app`` (``serve`` and ``export``);
- ``app.panels``: the VLIP/HZD and Analysis tabs.
"""
