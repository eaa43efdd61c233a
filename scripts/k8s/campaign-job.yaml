# A campaign as a Kubernetes Indexed Job: one pod per shard, all writing into one shared volume.
# Not tried on a cluster (none here); the shard logic it relies on is the campaign test's.
#
#   kubectl apply -f scripts/k8s/campaign-job.yaml
#
# Each pod runs `auv campaign $CAMPAIGN --out $OUT --jobs 2`; `auv` takes its shard from
# JOB_COMPLETION_INDEX (set by Kubernetes) of JOB_COMPLETIONS (set below: keep it equal to
# `completions`). A pod that fails is retried (backoffLimit) and flies only its runs
# without a result. Once the Job has succeeded (`kubectl wait --for=condition=complete
# job/auv-campaign`), merge the shards into the report with a second Job like this one, with
# `completions: 1`, `parallelism: 1`, no JOB_COMPLETIONS and the command
# `auv campaign merge /campaign/out/shards --out /campaign/out/report`. Replace IMAGE
# (an image with `auv` on PATH and the campaign's files under /campaign), the claim, the
# number of shards (three places) and the CPUs.
apiVersion: batch/v1
kind: Job
metadata:
  name: auv-campaign
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 4
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: IMAGE
          command: ["sh", "-c", 'exec auv campaign "$CAMPAIGN" --out "$OUT" --jobs 2']
          env:
            - name: JOB_COMPLETIONS
              value: "4"
            - name: CAMPAIGN
              value: /campaign/campaigns/smoke.toml
            - name: OUT
              value: /campaign/out/shards
          resources:
            requests:
              cpu: "2"
            limits:
              cpu: "2"
          volumeMounts:
            - name: out
              mountPath: /campaign/out
      volumes:
        - name: out
          persistentVolumeClaim:
            # A ReadWriteMany claim, shared by every pod (and by the merge).
            claimName: auv-campaign-out
