"""The paper's demonstration datasets: protocol recording (`lerobot-hdpl collect`), the
dataset card and Hub helpers (`hub`), and checks that a dataset fits a robot (`validation`).
Nothing here is imported by `import lerobot_hdpl`; LeRobot's own dataset code does the storage.
"""
