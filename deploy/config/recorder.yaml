# recorder: writes evfuse topics to MCAP files (https://mcap.dev): the IDL text of each type as the
# schema (encoding omgidl), the CDR payload of each sample (encoding cdr), log time = receive
# time, publish time = the sample's capture stamp; zstd chunks with message indexes, a summary
# and a footer. Writes go through a bounded queue to a writer thread: what does not fit is
# dropped and counted per topic (evfuse/health detail, the run report). `evfuse record` runs the
# same code from the command line; `evfuse mcap info|export|recover` and `evfuse replay` read it.
service:
  name: recorder                # instance name on evfuse/health
  log_level: info               # trace | debug | info | warn | error | critical | off
  health_rate_hz: 1.0           # Hz (0.01..100), rate of evfuse/health samples
dds:
  domain_id: 0                  # DDS domain (0..232)
  profiles_file: ../dds/evfuse_profiles.xml   # relative to this file
  participant_profile: evfuse_local           # see deploy/dds/evfuse_profiles.xml
  realtime_priority: 0          # SCHED_FIFO priority (1..99) of the DDS threads that receive and
                                # stamp samples (log time); 0: normal scheduling. Needs
                                # CAP_SYS_NICE or LimitRTPRIO= in the unit; refused: a warning
input:
  topics: []                    # TOPIC (an evfuse default topic name) or TOPIC:TYPE (TYPE: Image,
                                # EventPacket, TriggerPacket, DetectionList, FusedObjectList,
                                # ExtrinsicCalibration, ServiceHealth); [] = every default topic
output:
  path: /var/lib/evfuse/recordings/evfuse.mcap  # file name (relative paths: to this file; the
                                # folder is created at start); see timestamped, split_*
  timestamped: true             # insert _<UTC start, YYYYmmddTHHMMSSZ> before .mcap
  split_bytes: 4294967296       # bytes (0 = never, else >= 1048576): start the next file
                                # (_001, _002, ... before .mcap) once a file is this large
  split_duration_s: 0           # s (0 = never): start the next file once a file spans this long
  compression: zstd             # zstd | none: chunk compression
  zstd_level: 1                 # -7..19: libzstd level (negative = faster, higher = smaller)
  chunk_bytes: 4194304          # bytes (4096..268435456) of messages per chunk before compression;
                                # a recording cut off (SIGKILL, power loss) loses at most the
                                # open chunk
  sync_chunks: false            # fdatasync each chunk (power-loss safety; slower)
  queue_bytes: 1073741824       # bytes (16 MiB..64 GiB) of samples waiting for the writer thread;
                                # a sample beyond that is dropped (counted per topic)
  report_path: ""               # "" = off; else a JSON run report (per-topic counts, MB/s) at exit
