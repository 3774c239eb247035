# Yamcs server configuration of the D3 ground station (written into <data-dir>/etc by `deorbit ground up`;
# the @...@ fields are filled in at start-up). Loopback only.
services:
  - class: org.yamcs.http.HttpServer
    args:
      port: @HTTP_PORT@
      address: @LOOPBACK@

dataDir: @DATA_DIR@

instances:
  - @INSTANCE@

secretKey: @SECRET@
