"""``psp-ros monitor``: a match in the browser, live from the graph or from a bag.

``frames`` turns world states and learner statuses into the JSON the page draws (no
ROS); ``live`` follows a running match on the graph, ``recording`` plays a bag; ``server``
serves the page and a WebSocket that sends the newest frame at the page's frame rate.
"""
