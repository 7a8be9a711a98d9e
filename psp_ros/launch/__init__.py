"""The launcher of a distributed match (``psp-ros launch``), as a library.

- ``config``: the match file (``MatchLaunchConfig``), its checks, the run folder;
- ``processes``: one node process (``Child``), how it ended, stopping process groups;
- ``supervisor``: ``Launcher``, which starts, respawns, swaps and stops the nodes;
- ``monitor``: the launcher's own ROS node (status line, swap requests, the
  another-match guard);
- ``report``: the end-of-match text, the learners' agreement, the goal-rate plot;
- ``experiment``: an experiment spec's runs as distributed matches.

``psp_ros.cli.launch`` holds the command-line verbs over it.
"""
