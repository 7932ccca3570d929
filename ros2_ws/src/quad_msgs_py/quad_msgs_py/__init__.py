"""quad_msgs_py: the topic contract of quadft (names, types, QoS, frames, units) and conversions.

Every node takes its topic names from :mod:`quad_msgs_py.topics`; see this
package's README for the table.
"""
