# GTOS on Kubernetes: workers as a Deployment (one process and 1 CPU per pod), the coordinator
# as a Job with the run directory on a PersistentVolumeClaim (workers and trainer need no shared
# filesystem: assets travel over DDS), the trainer as a Deployment, and the Cyclone DDS config
# in a ConfigMap.
#   kubectl apply -f deploy/k8s/gtos.yaml
#   kubectl scale deployment/gtos-worker --replicas=32
# Image: one image with gtos-worker, gtos-coordinator and gtos-trainer on PATH and the repository's
# deploy/ folder at /opt/gtos/deploy (set `image:` below).
#
# Discovery: no multicast in most clusters, so Cyclone uses unicast peers (GTOS_DDS_PEERS).
# Cyclone 0.10 resolves a peer name once, at start, and keeps only its first address; a
# headless Service listing many pods is therefore no use as a peer list, and one pointing at a
# single pod goes stale when that pod is replaced. The coordinator and the trainer get plain
# (ClusterIP) Services on Cyclone's UDP ports instead: the name resolves before the pod exists,
# and the address stays the same across pod restarts. Every process lists both; workers are
# found by the coordinator from their own announcements (one side of a pair suffices).
# Ports: DDS domain 0, one process per pod (participant index 0): 7410 discovery, 7411 data.
---
apiVersion: v1
kind: ConfigMap
metadata:
  name: gtos-dds
  labels: {app.kubernetes.io/part-of: gtos}
data:
  # A copy of deploy/dds/cluster.xml (tests/dds_security/check_configs.sh checks they agree).
  cluster.xml: |
    <?xml version="1.0" encoding="utf-8"?>
    <!-- GTOS across hosts: one network interface, no multicast, unicast discovery to listed peers.
         Use with CYCLONEDDS_URI=file:///etc/gtos/dds/cluster.xml (see README.md).
         Required environment (participant creation fails with a message naming what is missing):
           GTOS_DDS_INTERFACE  this host's interface on the cluster network (eth0, ens3, ...)
           GTOS_DDS_PEERS      comma-separated hosts to send discovery to, no spaces, e.g.
                               "coord.lab,trainer.lab" or "10.0.0.5,10.0.0.6:7410". Listing a host on
                               one side of a pair suffices; names are resolved once, at start.
         Optional: GTOS_DDS_LEASE (default 10 s), GTOS_DDS_VERBOSITY, GTOS_DDS_LOG as in loopback.xml. -->
    <CycloneDDS xmlns="https://cdds.io/config">
      <Domain Id="any">
        <General>
          <Interfaces>
            <NetworkInterface name="${GTOS_DDS_INTERFACE:?set GTOS_DDS_INTERFACE to the cluster network interface, e.g. eth0}"/>
          </Interfaces>
          <AllowMulticast>false</AllowMulticast>
        </General>
        <Discovery>
          <ParticipantIndex>auto</ParticipantIndex>
          <MaxAutoParticipantIndex>49</MaxAutoParticipantIndex>
          <Peers>
            <Peer address="${GTOS_DDS_PEERS:?set GTOS_DDS_PEERS to comma-separated peer hosts}"/>
          </Peers>
          <!-- Longer than on loopback: a network hiccup shorter than the lease loses nothing. -->
          <LeaseDuration>${GTOS_DDS_LEASE:-10 s}</LeaseDuration>
        </Discovery>
        <Tracing>
          <Verbosity>${GTOS_DDS_VERBOSITY:-none}</Verbosity>
          <OutputFile>${GTOS_DDS_LOG:-stderr}</OutputFile>
        </Tracing>
      </Domain>
    </CycloneDDS>
---
apiVersion: v1
kind: Service
metadata:
  name: gtos-coordinator
  labels: {app.kubernetes.io/part-of: gtos}
spec:
  selector: {app: gtos-coordinator}
  ports:
    - {name: dds-discovery, protocol: UDP, port: 7410, targetPort: 7410}
    - {name: dds-data, protocol: UDP, port: 7411, targetPort: 7411}
---
apiVersion: v1
kind: Service
metadata:
  name: gtos-trainer
  labels: {app.kubernetes.io/part-of: gtos}
spec:
  selector: {app: gtos-trainer}
  ports:
    - {name: dds-discovery, protocol: UDP, port: 7410, targetPort: 7410}
    - {name: dds-data, protocol: UDP, port: 7411, targetPort: 7411}
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: gtos-runs
  labels: {app.kubernetes.io/part-of: gtos}
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests: {storage: 20Gi}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: gtos-worker
  labels: {app: gtos-worker, app.kubernetes.io/part-of: gtos}
spec:
  replicas: 4
  selector:
    matchLabels: {app: gtos-worker}
  template:
    metadata:
      labels: {app: gtos-worker, app.kubernetes.io/part-of: gtos}
    spec:
      terminationGracePeriodSeconds: 20
      containers:
        - name: worker
          image: gtos:latest
          imagePullPolicy: IfNotPresent
          command: [gtos-worker, --threads, "1", --cache, /cache]
          env:
            - {name: CYCLONEDDS_URI, value: "file:///etc/gtos/dds/cluster.xml"}
            - {name: GTOS_DDS_INTERFACE, value: eth0}
            - {name: GTOS_DDS_PEERS, value: "gtos-coordinator,gtos-trainer"}
          resources:
            requests: {cpu: "1", memory: 1Gi}
            limits: {cpu: "1", memory: 2Gi}
          volumeMounts:
            - {name: dds, mountPath: /etc/gtos/dds, readOnly: true}
            - {name: cache, mountPath: /cache}
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
      volumes:
        - name: dds
          configMap: {name: gtos-dds}
        - name: cache
          emptyDir: {}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: gtos-trainer
  labels: {app: gtos-trainer, app.kubernetes.io/part-of: gtos}
spec:
  replicas: 1
  selector:
    matchLabels: {app: gtos-trainer}
  template:
    metadata:
      labels: {app: gtos-trainer, app.kubernetes.io/part-of: gtos}
    spec:
      containers:
        - name: trainer
          image: gtos:latest
          imagePullPolicy: IfNotPresent
          command: [gtos-trainer, --watch]
          env:
            - {name: CYCLONEDDS_URI, value: "file:///etc/gtos/dds/cluster.xml"}
            - {name: GTOS_DDS_INTERFACE, value: eth0}
            - {name: GTOS_DDS_PEERS, value: "gtos-coordinator,gtos-trainer"}
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "2", memory: 4Gi}
          volumeMounts:
            - {name: dds, mountPath: /etc/gtos/dds, readOnly: true}
            - {name: work, mountPath: /work}
          workingDir: /work
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
      volumes:
        - name: dds
          configMap: {name: gtos-dds}
        - name: work
          emptyDir: {}
---
apiVersion: batch/v1
kind: Job
metadata:
  name: gtos-coordinator
  labels: {app: gtos-coordinator, app.kubernetes.io/part-of: gtos}
spec:
  # A crashed coordinator restarts in the same pod (same address) and resumes from its job
  # store on the volume; a replaced pod resumes as well.
  backoffLimit: 6
  template:
    metadata:
      labels: {app: gtos-coordinator, app.kubernetes.io/part-of: gtos}
    spec:
      restartPolicy: OnFailure
      securityContext: {fsGroup: 10001}
      containers:
        - name: coordinator
          image: gtos:latest
          imagePullPolicy: IfNotPresent
          command: [gtos-coordinator, run, --config, /opt/gtos/deploy/presets/quick.yaml,
                    --run-dir, /runs/main, --deploy-dir, /opt/gtos/deploy, --executor, dds]
          env:
            - {name: CYCLONEDDS_URI, value: "file:///etc/gtos/dds/cluster.xml"}
            - {name: GTOS_DDS_INTERFACE, value: eth0}
            - {name: GTOS_DDS_PEERS, value: "gtos-coordinator,gtos-trainer"}
          resources:
            requests: {cpu: "1", memory: 2Gi}
            limits: {cpu: "2", memory: 4Gi}
          volumeMounts:
            - {name: dds, mountPath: /etc/gtos/dds, readOnly: true}
            - {name: runs, mountPath: /runs}
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
      volumes:
        - name: dds
          configMap: {name: gtos-dds}
        - name: runs
          persistentVolumeClaim: {claimName: gtos-runs}
