# One resumable shard of an omnisynth table per index of an Indexed Job,
# then a Job that merges them. The scripts come from a ConfigMap:
#   kubectl create configmap omnisynth-deploy --from-file=deploy/build-shard.sh --from-file=deploy/merge.sh
#   kubectl apply -f deploy/kubernetes/build-table.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/omnisynth-shards
#   kubectl create -f deploy/kubernetes/merge-table.yaml
# A pod that is evicted or fails is restarted for its index and continues the
# shard from its last checkpoint (build-shard.sh passes --resume); the shard
# files live on the shared volume, so completions must equal SHARDS.
apiVersion: batch/v1
kind: Job
metadata:
  name: omnisynth-shards
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 6
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: omnisynth:latest
          command: ["/bin/sh", "/deploy/build-shard.sh"]
          env:
            - name: SHARDS
              value: "16"
            - name: OUT_DIR
              value: /data/omnisynth
            - name: GRID_ARGS
              value: "--extent 12 --xy-cells 1200 --theta-cells 720"
            - name: BACKEND
              value: auto
          resources:
            requests:
              cpu: "16"
              memory: 4Gi
          volumeMounts:
            - { name: deploy, mountPath: /deploy }
            - { name: data, mountPath: /data }
      volumes:
        - name: deploy
          configMap: { name: omnisynth-deploy }
        - name: data
          persistentVolumeClaim: { claimName: omnisynth-data }
