# drivers/sim: targets are added by the issue that builds this driver.
