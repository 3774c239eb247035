# Yamcs instance "d3": archive services, the two UDP links and the generated mission database.
services:
  - class: org.yamcs.archive.XtceTmRecorder
  - class: org.yamcs.archive.ParameterRecorder
  - class: org.yamcs.archive.AlarmRecorder
  - class: org.yamcs.archive.EventRecorder
  - class: org.yamcs.archive.ReplayServer
  - class: org.yamcs.ProcessorCreatorService
    args:
      name: realtime
      type: realtime
  - class: org.yamcs.archive.CommandHistoryRecorder
  - class: org.yamcs.parameterarchive.ParameterArchive
    args:
      realtimeFiller:
        enabled: true

dataLinks:
  # Telemetry: annotated space packets from the deorbit front-end (one per datagram). The packet time is
  # the annotation's first 8 bytes (ms since 1970 UTC), its sequence number the next 4.
  - name: tm_in
    class: org.yamcs.tctm.UdpTmDataLink
    stream: tm_realtime
    port: @YAMCS_TM_PORT@
    packetPreprocessorClassName: org.yamcs.tctm.GenericPacketPreprocessor
    packetPreprocessorArgs:
      timestampOffset: 0
      seqCountOffset: 8
      rootContainer: /D3/frame
      timeEncoding:
        type: FIXED
        size: 8
        multiplier: 1.0
        epoch: UNIX
  # Telecommands: the bytes of /D3/AUTHENTICATED_TC's argument, one packet per datagram, to the spacecraft.
  - name: tc_out
    class: org.yamcs.tctm.UdpTcDataLink
    stream: tc_realtime
    host: @LOOPBACK@
    port: @TC_PORT@

mdb:
  - type: xtce
    args:
      file: @MDB_FILE@

streamConfig:
  tm:
    - name: tm_realtime
      processor: realtime
    - name: tm_dump
  cmdHist: ["cmdhist_realtime", "cmdhist_dump"]
  event: ["events_realtime", "events_dump"]
  param: ["pp_realtime", "pp_dump", "sys_param", "proc_param"]
  parameterAlarm: ["alarms_realtime"]
  tc:
    - name: tc_realtime
      processor: realtime
